#pragma once
// Closing the loop with a real slicer (README, "Fitting the infill to your slicer"): the design's
// shell model is a stand-in for what the slicer really lays (perimeters, skins, solid infill in
// thin parts), so after slicing, the material the G-code deposits in each design cell is measured
// and Phase 1 is solved again with it: per cell, the measured material minus its sparse infill is
// fixed, and the sparse infill scales with the cell's new fraction. The base (a, r) and U's place
// stay, so the meshes and the plate do not change; only densities do.

#include <filesystem>
#include <string>
#include <vector>

#include "core/result.h"
#include "design/design_toy.h"
#include "gcode/measure.h"
#include "mass/moments.h"
#include "verify/verify.h"

namespace rolypoly::verify {

// What the G-code deposits, toy frame, volumes (mm³, mm⁴).
struct SlicedCells {
  std::vector<mass::Moments> model;   // per grid cell of U: all model material
  std::vector<mass::Moments> sparse;  // per grid cell of U: its sparse infill
  mass::Moments upper_elsewhere;      // U's material outside the grid
  mass::Moments base;                 // L
};

// Errors: those of reading the G-code; kInvalidArgument when U or L has no material.
Result<SlicedCells> measure_sliced_cells(const std::filesystem::path& gcode,
                                         const record::DesignRecord& design,
                                         gcode::ReadOptions options);

struct RefitOutcome {
  double predicted_off_axis_mm = 0.0;  // of the refitted toy as the measured model sees it
  double predicted_com_z_mm = 0.0;
  bool reaches_axis = true;      // no shift of U was needed
  Vec2 moved_mm = Vec2::Zero();  // how far U was moved on the base (only without a peg)
  std::size_t levels = 0;
};

// Re-solves the infill of `d` with the measured material and updates its cell fractions,
// levels (and their region meshes) and check (the prediction, from the measured model).
// When the infill cannot reach the axis and no peg pins U, U is moved on the base by the
// least amount that does (d.shift_mm, d.upper_toy and d.grid follow).
// Errors: those of solve_infill.
Result<RefitOutcome> refit_infill(design::Design& d, const design::DesignSettings& settings,
                                  const SlicedCells& measured);

}  // namespace rolypoly::verify
