#include "gcode/pause_insert.h"

#include <fmt/core.h>

#include <optional>
#include <utility>

#include "core/text.h"
#include "gcode/gcode_line.h"
#include "gcode/line_reader.h"

namespace rolypoly::gcode {
namespace {

// A layer start held longer than this without a z is not waited on any further.
constexpr std::size_t kMaxHeldLines = 4096;
constexpr double kZToleranceMm = 1e-4;  // slicers print z to 3 decimals

bool needs_message(std::string_view command) {
  return command == "M0" || command == "M1" || command == "M25" || command == "M226";
}

}  // namespace

std::vector<std::string> pause_block(const PauseSpec& spec, double layer_z_mm) {
  std::vector<std::string> lines;
  lines.push_back(
      fmt::format("{} ({}) into the base's cavity, whose roof is at z {:.3f} mm, before the "
                  "layer at z {:.3f} mm",
                  kPauseMarker, spec.what.empty() ? "see design.json" : spec.what,
                  spec.closing_z_mm, layer_z_mm));
  if (needs_message(spec.command)) lines.push_back("M117 " + spec.message);
  lines.push_back(spec.command);
  lines.push_back("; rolypoly: end of pause");
  return lines;
}

PauseInserter::PauseInserter(PauseSpec spec) : spec_(std::move(spec)) {}

Status PauseInserter::flush(const EmitFn& emit) {
  for (const std::string& l : held_)
    if (Status s = emit(l); !s) return s;
  held_.clear();
  wait_ = Wait::kNone;
  return Unit{};
}

Status PauseInserter::decide(double z, const EmitFn& emit) {
  ++result_.layers_seen;
  if (z > spec_.closing_z_mm + kZToleranceMm) {
    for (const std::string& l : pause_block(spec_, z))
      if (Status s = emit(l); !s) return s;
    result_.inserted = true;
    result_.layer_z_mm = z;
    result_.before_line = held_first_line_;
    done_ = true;
  }
  return flush(emit);
}

Status PauseInserter::feed(std::string_view line, const EmitFn& emit) {
  ++line_no_;
  if (done_) return emit(line);
  const std::string_view t = trim(line);
  if (t.starts_with(kPauseMarker)) {
    result_.already_present = true;
    done_ = true;
    if (Status s = flush(emit); !s) return s;
    return emit(line);
  }
  const std::string_view comment = t.starts_with(';') ? trim(t.substr(1)) : std::string_view();
  if (const LayerMarker marker = layer_marker(comment); marker != LayerMarker::kNone) {
    // A new layer start while the last one's z is still unknown: let the old one go.
    if (Status s = flush(emit); !s) return s;
    held_.emplace_back(line);
    held_first_line_ = line_no_;
    marker_ = marker;
    wait_ = marker == LayerMarker::kCuraLayer ? Wait::kMove : Wait::kZComment;
    return Unit{};
  }
  if (wait_ == Wait::kNone) return emit(line);
  held_.emplace_back(line);
  if (wait_ == Wait::kZComment)
    if (const std::optional<double> z = layer_z_of(marker_, comment)) return decide(*z, emit);
  if (wait_ == Wait::kMove) {
    const GcodeLine g = parse_gcode_line(line);
    if ((g.is('G', 0) || g.is('G', 1)) && g.has_value('Z'))
      return decide(g.value_or('Z', 0.0), emit);
  }
  if (held_.size() > kMaxHeldLines) return flush(emit);
  return Unit{};
}

Status PauseInserter::finish(const EmitFn& emit) { return flush(emit); }

Result<std::string> insert_pause(std::string_view gcode, const PauseSpec& spec,
                                 PauseResult* result) {
  std::string out;
  out.reserve(gcode.size() + 256);
  PauseInserter inserter(spec);
  const EmitFn emit = [&out](std::string_view l) -> Status {
    out.append(l);
    out.push_back('\n');
    return Unit{};
  };
  LineLimits limits;
  limits.max_line_bytes = gcode.size() + 1;
  if (Status s = split_lines(
          gcode, limits, [&](std::string_view l, std::size_t) { return inserter.feed(l, emit); });
      !s)
    return s.error();
  if (Status s = inserter.finish(emit); !s) return s.error();
  if (result) *result = inserter.result();
  const PauseResult& r = inserter.result();
  if (!r.inserted && !r.already_present)
    return make_error(
        ErrorCode::kInvalidArgument,
        r.layers_seen == 0
            ? std::string(
                  "the G-code has no layer markers (;LAYER_CHANGE with ;Z:, ;LAYER:, or "
                  "; CHANGE_LAYER with ; Z_HEIGHT:) to place the weight's pause at: slice with "
                  "PrusaSlicer, OrcaSlicer, BambuStudio or Cura")
            : fmt::format("no layer of the G-code ({} layers) lies above the cavity's roof at z "
                          "{:.3f} mm: is it sliced from this design?",
                          r.layers_seen, spec.closing_z_mm));
  return out;
}

}  // namespace rolypoly::gcode
