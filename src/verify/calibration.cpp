#include "verify/calibration.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace rolypoly::verify {

double CalibrationCube::interior_mm3() const {
  print_model::PrintProfile print;
  print.perimeters = perimeters;
  print.line_width_mm = line_width_mm;
  print.layer_height_mm = layer_height_mm;
  const double inset = layer_model::fill_inset_mm(rules, print, layer_height_mm);
  const double across = std::max(0.0, side_mm - 2.0 * inset);
  const double tall = std::max(0.0, side_mm - (top_layers + bottom_layers) * layer_height_mm);
  return across * across * tall;
}

std::string cube_stl(double s) {
  const double v[8][3] = {{0, 0, 0}, {s, 0, 0}, {s, s, 0}, {0, s, 0},
                          {0, 0, s}, {s, 0, s}, {s, s, s}, {0, s, s}};
  const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                        {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  std::string out = "solid rolypoly_calibration_cube\n";
  for (const auto& t : f) {
    out += " facet normal 0 0 0\n  outer loop\n";
    for (int k = 0; k < 3; ++k)
      out += fmt::format("   vertex {} {} {}\n", v[t[k]][0], v[t[k]][1], v[t[k]][2]);
    out += "  endloop\n endfacet\n";
  }
  return out + "endsolid rolypoly_calibration_cube\n";
}

CalibrationPoint point_from_sparse(const CalibrationCube& cube, double nominal, double sparse) {
  const double interior = cube.interior_mm3();
  return {nominal, sparse, interior > 0 ? std::clamp(sparse / interior, 0.0, 1.0) : 0.0};
}

CalibrationPoint point_from_mass(const CalibrationCube& cube, double nominal, double mass_g,
                                 double density_g_cm3) {
  const double sparse = std::max(0.0, mass_g / density_g_cm3 * 1000.0 - cube.shell_mm3());
  return point_from_sparse(cube, nominal, sparse);
}

Result<print_model::DensityProfile> make_profile(std::vector<CalibrationPoint> points,
                                                 const std::string& slicer,
                                                 const std::string& pattern,
                                                 const std::string& name) {
  if (points.empty()) return make_error(ErrorCode::kInvalidArgument, "no calibration points");
  std::sort(points.begin(), points.end(),
            [](const auto& a, const auto& b) { return a.nominal_percent < b.nominal_percent; });
  print_model::DensityProfile p;
  p.name = name;
  p.measured = true;
  p.slicer = slicer;
  p.pattern = pattern;
  p.points.emplace_back(0.0, 0.0);
  for (const CalibrationPoint& c : points) {
    if (!(c.nominal_percent > 0 && c.nominal_percent <= 100))
      return make_error(ErrorCode::kInvalidArgument,
                        fmt::format("nominal {} % is outside (0, 100]", c.nominal_percent));
    if (c.nominal_percent <= p.points.back().first) continue;  // duplicates: first wins
    // Strictly increasing, so that the profile inverts (nominal_for_fraction).
    p.points.emplace_back(c.nominal_percent,
                          std::min(1.0, std::max(c.fraction, p.points.back().second + 1e-4)));
  }
  // Slicers print 100 % as solid infill: the fraction the shell model takes for solid.
  if (p.points.back().first < 100.0) p.points.emplace_back(100.0, 1.0);
  return p;
}

std::string profile_json(const print_model::DensityProfile& p, const CalibrationCube& cube,
                         const std::vector<CalibrationPoint>& points, const std::string& note) {
  nlohmann::ordered_json j;
  j["kind"] = "density";
  j["name"] = p.name;
  j["measured"] = true;
  j["slicer"] = p.slicer;
  j["pattern"] = p.pattern;
  j["note"] = note;
  j["cube"] = {{"side_mm", cube.side_mm},
               {"perimeters", cube.perimeters},
               {"line_width_mm", cube.line_width_mm},
               {"layer_height_mm", cube.layer_height_mm},
               {"top_layers", cube.top_layers},
               {"bottom_layers", cube.bottom_layers},
               {"interior_mm3", cube.interior_mm3()}};
  nlohmann::ordered_json measured = nlohmann::ordered_json::array();
  for (const CalibrationPoint& c : points)
    measured.push_back({{"nominal_percent", c.nominal_percent},
                        {"sparse_infill_mm3", c.sparse_mm3},
                        {"fraction", c.fraction}});
  j["measurements"] = measured;
  nlohmann::ordered_json pts = nlohmann::ordered_json::array();
  for (const auto& [x, y] : p.points)
    pts.push_back(nlohmann::ordered_json::array({x, std::round(y * 10000.0) / 10000.0}));
  j["points"] = pts;
  return j.dump(2) + "\n";
}

double cura_line_distance_mm(const std::string& pattern, double w, double d) {
  if (d <= 0) return 0.0;
  double factor = 1.0;
  if (pattern == "grid" || pattern == "tetrahedral" || pattern == "quarter_cubic") factor = 2.0;
  if (pattern == "cubic" || pattern == "triangles" || pattern == "trihexagon" ||
      pattern == "cubicsubdiv")
    factor = 3.0;
  if (pattern == "lightning") factor = 1.6;
  return w * 100.0 / d * factor;
}

}  // namespace rolypoly::verify
