#include "postprocess/weight_pause.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cassert>
#include <system_error>

#include "core/atomic_file.h"
#include "gcode/line_reader.h"

namespace rolypoly::postprocess {

gcode::PauseSpec weight_pause_spec(const record::DesignRecord& design) {
  assert(design.weight_pocket && "weight_pause_spec without a pocket");
  const design::WeightPocket& p = *design.weight_pocket;
  gcode::PauseSpec spec;
  spec.closing_z_mm = p.closing_plate_z_mm(design.base.shape);
  if (design.plate)
    spec.closing_z_mm = design.plate->base.toy_to_plate.apply(Vec3(0, 0, p.bottom_z_mm)).z();
  spec.command =
      design.settings.printer.pause_gcode.empty() ? "M601" : design.settings.printer.pause_gcode;
  spec.what = fmt::format("{}, {:.2f} g", p.weight.name, p.weight.mass_g());
  return spec;
}

Result<PostprocessResult> postprocess_with_weight_pause(const std::filesystem::path& gcode,
                                                        const record::DesignRecord& design,
                                                        bool check_only,
                                                        const PostprocessRun& run) {
  // Without a pocket, or only reporting, or when the file may not be edited: postprocess as is
  // (it reports the read-only file itself).
  if (!design.weight_pocket || check_only || ::access(gcode.c_str(), W_OK) != 0) return run(gcode);

  const std::filesystem::path copy =
      gcode.parent_path() / ("." + gcode.filename().string() + ".rolypoly-pause");
  gcode::PauseInserter inserter(weight_pause_spec(design));
  {
    Result<AtomicFile> out = AtomicFile::create(copy);
    if (!out) return out.error();
    const gcode::EmitFn emit = [&](std::string_view line) -> Status {
      if (Status w = out->write(line); !w) return w;
      return out->write("\n");
    };
    Status s = gcode::read_lines(
        gcode, gcode::LineLimits{},
        [&](std::string_view line, std::size_t) { return inserter.feed(line, emit); });
    if (s) s = inserter.finish(emit);
    if (!s) return s.error();
    const gcode::PauseResult& pr = inserter.result();
    if (!pr.inserted && !pr.already_present)
      return make_error(
          ErrorCode::kInvalidArgument,
          fmt::format("no layer lies above the weight pocket's roof at z {:.3f} mm ({} layers "
                      "found): is this G-code sliced from the design's toy.3mf?",
                      weight_pause_spec(design).closing_z_mm, pr.layers_seen),
          gcode.string());
    if (Status c = out->commit(); !c) return c.error();
  }
  std::error_code ec;
  std::filesystem::permissions(copy, std::filesystem::status(gcode, ec).permissions(), ec);
  Result<PostprocessResult> result = run(copy);
  const bool written =
      result && (result->outcome == Outcome::kWritten || result->outcome == Outcome::kCorrected);
  if (written) {
    std::filesystem::rename(copy, gcode, ec);
    if (ec) {
      std::filesystem::remove(copy, ec);
      return make_error(ErrorCode::kIo,
                        std::string(kWriteFailure) + "cannot replace the file: " + ec.message(),
                        gcode.string());
    }
    const gcode::PauseResult& pr = inserter.result();
    if (pr.inserted)
      result->notes.push_back(fmt::format(
          "{} inserted before the layer at z {:.2f} mm: put the weight ({}) in "
          "the base's cavity when the printer pauses there",
          weight_pause_spec(design).command, pr.layer_z_mm, design.weight_pocket->weight.name));
    return result;
  }
  std::filesystem::remove(copy, ec);
  if (!result) {
    Error e = result.error();
    if (e.where == copy.string()) e.where = gcode.string();
    return e;
  }
  return result;
}

}  // namespace rolypoly::postprocess
