#include "cli/design_slicer_loop.h"

#include <fmt/core.h>

#include <system_error>

#include "record/design_record.h"
#include "slicer/design_folder.h"
#include "slicer/run_slicer.h"
#include "verify/slicer_fit.h"
#include "verify/verify.h"

namespace rolypoly::cli {

Result<SlicerLoopResult> fit_design_to_slicer(design::Design& d, const record::DesignInputs& inputs,
                                              const mesh::ValidationReport& validation,
                                              const std::filesystem::path& folder,
                                              const SlicerLoopOptions& options,
                                              Terminal& terminal) {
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
    std::error_code ec;
    std::filesystem::remove_all(folder / "regions", ec);  // level names change between rounds
    if (Status w = slicer::write_design_folder(d, inputs, validation, folder); !w) return w.error();
    terminal.info(fmt::format("slicer round {}: slicing with {} ...", round, options.slicer));
    Result<slicer::SliceOutcome> sliced = slicer::slice_design_folder(request);
    if (!sliced) return sliced.error();
    result.gcode = sliced->gcode;
    Result<verify::Design> loaded = verify::load_design(folder / "design.json");
    if (!loaded) return loaded.error();
    const record::DesignRecord* record = &loaded->record;
    Result<verify::VerifyReport> as_sliced = verify::verify_print(sliced->gcode, *loaded, read);
    if (!as_sliced) return as_sliced.error();
    const design::ToyCheck& c = as_sliced->check;
    result.rounds.push_back({c.off_axis_mm, c.whole.center_of_mass_mm, c.whole.mass_g,
                             d.check.whole.center_of_mass_mm.z(), d.check.whole.mass_g});
    terminal.info(
        fmt::format("slicer round {}: as sliced {:.3f} mm off the axis, centre of mass {:.2f} mm "
                    "high (design {:.2f} mm), "
                    "{:.2f} g (design {:.2f} g)",
                    round, c.off_axis_mm, c.whole.center_of_mass_mm.z(),
                    d.check.whole.center_of_mass_mm.z(), c.whole.mass_g, d.check.whole.mass_g));
    if (c.off_axis_mm <= options.tolerance_mm) {
      result.converged = true;
      break;
    }
    if (round == options.max_rounds) break;
    Result<verify::SlicedCells> cells = verify::measure_sliced_cells(sliced->gcode, *record, read);
    if (!cells) return cells.error();
    Result<verify::RefitOutcome> refit = verify::refit_infill(d, inputs.settings, *cells);
    if (!refit) return refit.error();
    if (refit->moved_mm.norm() > 0)
      terminal.info(
          fmt::format("slicer round {}: the infill alone cannot reach the axis: U moved ({:+.2f}, "
                      "{:+.2f}) mm on the base",
                      round, refit->moved_mm.x(), refit->moved_mm.y()));
    else if (!refit->reaches_axis)
      d.notes.push_back(
          "the slicer's shell pulls the centre of mass further off the axis than the infill can "
          "bring back, and the peg keeps U in place: try --no-peg or a larger --height");
  }
  const SlicerRound& first = result.rounds.front();
  const SlicerRound& last = result.rounds.back();
  d.notes.push_back(fmt::format(
      "fitted to {} in {} slicing round(s){}: as sliced {:.3f} → {:.3f} mm off the axis, centre of "
      "mass "
      "{:.2f} → {:.2f} mm high, {:.2f} → {:.2f} g; {} is the last round's G-code",
      options.slicer, result.rounds.size(), result.converged ? "" : " (not within the tolerance)",
      first.off_axis_mm, last.off_axis_mm, first.center_of_mass_mm.z(), last.center_of_mass_mm.z(),
      first.mass_g, last.mass_g, result.gcode.filename().string()));
  // The design record and the report carry the fit (its notes); the densities are those
  // the last G-code was sliced with.
  if (Status w = slicer::write_design_folder(d, inputs, validation, folder); !w) return w.error();
  return result;
}

}  // namespace rolypoly::cli
