#include "design/toy_check.h"

#include <cmath>
#include <numbers>

namespace rolypoly::design {

ToyCheck check_toy(const mass::Moments& upper_mass, const mass::Moments& base_mass,
                   const BaseShape& shape, double footprint_radius_mm) {
  ToyCheck c;
  c.upper = mass::mass_properties_of_mass(upper_mass);
  c.base = mass::mass_properties_of_mass(base_mass);
  c.whole = mass::mass_properties_of_mass(upper_mass + base_mass);
  const double a = shape.a_per_mm, r = shape.radius_mm;
  const double cm = c.whole.center_of_mass_mm.z();
  c.righting_height_mm = righting_height_mm(shape);
  c.margin_mm = c.righting_height_mm - cm;
  c.margin_ratio = 2 * a * cm;
  c.off_axis_mm = c.whole.center_of_mass_mm.head<2>().norm();
  // docs/design.md: a sideways offset x0 leans the toy by about x0 / (R − c_M).
  const double to_deg = 180.0 / std::numbers::pi;
  if (c.margin_mm > 0) {
    c.lean_deg = std::atan(c.off_axis_mm / c.margin_mm) * to_deg;
    c.lean_per_0_1mm_deg = std::atan(0.1 / c.margin_mm) * to_deg;
    const double upper_share = c.whole.mass_g > 0 ? c.upper.mass_g / c.whole.mass_g : 1.0;
    c.lean_per_0_1mm_glue_deg = std::atan(0.1 * upper_share / c.margin_mm) * to_deg;
  } else {
    c.lean_deg = c.lean_per_0_1mm_deg = c.lean_per_0_1mm_glue_deg = 90.0;
  }
  c.stability_term = cm / (1.0 / (2 * a) + a * r * r);
  c.shape_term = footprint_radius_mm > 0 ? (footprint_radius_mm - r) * (footprint_radius_mm - r) /
                                               (footprint_radius_mm * footprint_radius_mm)
                                         : 0.0;
  c.amplitude_term = std::atan2(1.0, 2 * a * r);
  c.amplitude_deg = swing_amplitude_deg(shape);
  c.balance = classify_balance(shape, cm);
  return c;
}

}  // namespace rolypoly::design
