#pragma once
// Measured-density profiles (docs/print-model.md, "Measured-density profiles"): what volume
// fraction a slicer's nominal infill % really deposits. A calibration cube of side s, sliced with
// t top / b bottom layers of height l, has the interior that sparse infill fills,
// (s − 2d)² (s − (t + b) l), d the slicer's fill inset (layer_model::fill_inset_mm): the same
// layer model the design uses. Its measured fraction is the G-code's sparse-infill volume over
// that interior, or, from a weighed cube, (mass / ρ − shell volume) over it.

#include <string>
#include <vector>

#include "core/result.h"
#include "layer_model/printed_part.h"
#include "print_model/profiles.h"

namespace rolypoly::verify {

struct CalibrationCube {
  double side_mm = 30.0;
  int perimeters = 2;
  double line_width_mm = 0.45;
  double layer_height_mm = 0.2;
  int top_layers = 5, bottom_layers = 4;
  layer_model::ShellRules rules = layer_model::ShellRules::kPrusaSlicer;

  double interior_mm3() const;
  double shell_mm3() const { return side_mm * side_mm * side_mm - interior_mm3(); }
};

// ASCII STL of the cube, corner at the origin.
std::string cube_stl(double side_mm);

struct CalibrationPoint {
  double nominal_percent = 0.0;
  double sparse_mm3 = 0.0;  // measured sparse infill
  double fraction = 0.0;    // sparse_mm3 / interior, clamped to [0, 1]
};

CalibrationPoint point_from_sparse(const CalibrationCube& cube, double nominal_percent,
                                   double sparse_mm3);
// From a weighed cube: the shell is taken as solid.
CalibrationPoint point_from_mass(const CalibrationCube& cube, double nominal_percent, double mass_g,
                                 double density_g_cm3);

// The profile through the points, sorted, with (0, 0) and (100 %, 1) added (slicers print
// 100 % as solid infill) and the fractions made strictly increasing (a point at or below
// the one before takes it plus 0.0001), so that the profile inverts.
// Errors: kInvalidArgument with no points or a nominal % outside (0, 100].
Result<print_model::DensityProfile> make_profile(std::vector<CalibrationPoint> points,
                                                 const std::string& slicer,
                                                 const std::string& pattern,
                                                 const std::string& name);

// The profile file ("kind": "density", "measured": true), with the cube and a note.
std::string profile_json(const print_model::DensityProfile& profile, const CalibrationCube& cube,
                         const std::vector<CalibrationPoint>& points, const std::string& note);

// Cura's infill_line_distance for a pattern at a density (fdmprinter.def.json): lines and
// gyroid w·100/d, grid, tetrahedral, quarter cubic ×2, cubic, triangles, trihexagon ×3,
// lightning ×1.6 (its formula for infill_line_distance); 0 for 0 %.
double cura_line_distance_mm(const std::string& pattern, double line_width_mm,
                             double density_percent);

}  // namespace rolypoly::verify
