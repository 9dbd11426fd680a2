#include "verify/slicer_loop.h"

#include <fmt/core.h>

#include <system_error>

#include "record/design_record.h"
#include "slicer/run_slicer.h"
#include "verify/slicer_fit.h"
#include "verify/verify.h"

namespace rolypoly::verify {
namespace {

void say(const LoopLog& log, const std::string& line) {
  if (log) log(line);
}

// One slicing round: write the folder, slice it, and measure the G-code as printed.
struct Sliced {
  std::filesystem::path gcode;
  Design design;  // the record and its meshes, as verify read them
  design::ToyCheck as_sliced;
  std::optional<double> print_time_s;
};

Result<Sliced> slice_round(const design::Design& d, const std::filesystem::path& folder,
                           const slicer::SliceRequest& request, const gcode::ReadOptions& read,
                           const WriteDesignFolder& write_folder) {
  std::error_code ec;
  std::filesystem::remove_all(folder / "regions", ec);  // level names change between rounds
  if (Status w = write_folder(d); !w) return w.error();
  Result<slicer::SliceOutcome> sliced = slicer::slice_design_folder(request);
  if (!sliced) return sliced.error();
  Result<Design> design = load_design(folder / "design.json");
  if (!design) return design.error();
  Result<VerifyReport> as_sliced = verify_print(sliced->gcode, *design, read);
  if (!as_sliced) return as_sliced.error();
  return Sliced{sliced->gcode, std::move(*design), as_sliced->check,
                as_sliced->extrusion.estimated_time_s};
}

std::string fit_note(const SlicerLoopOptions& options, const SlicerLoopResult& result) {
  const SlicerRound& first = result.rounds.front();
  const SlicerRound& last = result.rounds.back();
  return fmt::format(
      "fitted to {} in {} slicing round(s){}: as sliced {:.3f} → {:.3f} mm off the axis, centre "
      "of mass {:.2f} → {:.2f} mm high, {:.2f} → {:.2f} g; {} is the last round's G-code",
      options.slicer, result.rounds.size(), result.converged ? "" : " (not within the tolerance)",
      first.off_axis_mm, last.off_axis_mm, first.center_of_mass_mm.z(), last.center_of_mass_mm.z(),
      first.mass_g, last.mass_g, result.gcode.filename().string());
}

}  // namespace

Result<SlicerLoopResult> fit_design_to_slicer(
    design::Design& d, const design::DesignSettings& settings, const std::filesystem::path& folder,
    const SlicerLoopOptions& options, const WriteDesignFolder& write_folder, const LoopLog& log) {
  Result<slicer::SlicerKind> kind = slicer::parse_slicer_kind(options.slicer);
  if (!kind) return kind.error();
  slicer::SliceRequest request;
  request.kind = *kind;
  request.folder = folder;
  request.program = options.program;
  if (!options.config.empty()) request.config_ini = options.config;
  gcode::ReadOptions read;
  read.bead_below_nozzle = true;
  // CuraEngine's G-code does not name its filament: it is sliced for this one.
  if (*kind == slicer::SlicerKind::kCuraEngine)
    read.filament_diameter_mm = request.filament_diameter_mm;

  SlicerLoopResult result;
  for (int round = 1; round <= options.max_rounds; ++round) {
    say(log, fmt::format("slicer round {}: slicing with {} ...", round, options.slicer));
    Result<Sliced> sliced = slice_round(d, folder, request, read, write_folder);
    if (!sliced) return sliced.error();
    result.gcode = sliced->gcode;
    result.print_time_s = sliced->print_time_s;
    const design::ToyCheck& c = sliced->as_sliced;
    result.rounds.push_back({c.off_axis_mm, c.whole.center_of_mass_mm, c.whole.mass_g,
                             d.check.whole.center_of_mass_mm.z(), d.check.whole.mass_g});
    say(log,
        fmt::format("slicer round {}: as sliced {:.3f} mm off the axis, centre of mass {:.2f} mm "
                    "high (design {:.2f} mm), {:.2f} g (design {:.2f} g)",
                    round, c.off_axis_mm, c.whole.center_of_mass_mm.z(),
                    d.check.whole.center_of_mass_mm.z(), c.whole.mass_g, d.check.whole.mass_g));
    if (c.off_axis_mm <= options.tolerance_mm) {
      result.converged = true;
      break;
    }
    if (round == options.max_rounds) break;
    Result<SlicedCells> cells = measure_sliced_cells(sliced->gcode, sliced->design.record, read);
    if (!cells) return cells.error();
    Result<RefitOutcome> refit = refit_infill(d, settings, *cells);
    if (!refit) return refit.error();
    if (refit->moved_mm.norm() > 0) {
      update_shift_note(d);
      say(log, fmt::format("slicer round {}: the infill alone cannot reach the axis: U moved "
                           "({:+.2f}, {:+.2f}) mm on the base",
                           round, refit->moved_mm.x(), refit->moved_mm.y()));
    } else if (!refit->reaches_axis) {
      d.notes.push_back(
          "the slicer's shell pulls the centre of mass further off the axis than the infill can "
          "bring back, and the peg keeps U in place: try without --peg, or a larger --height");
    }
  }
  d.notes.push_back(fit_note(options, result));
  // The design record and the report carry the fit (its notes); the densities are those
  // the last G-code was sliced with.
  if (Status w = write_folder(d); !w) return w.error();
  return result;
}

}  // namespace rolypoly::verify
