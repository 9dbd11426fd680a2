#include "design/base_shape.h"

#include <cassert>
#include <cmath>
#include <numbers>

namespace rolypoly::design {

double base_mass_g(const BaseShape& base, double density_g_cm3) {
  const double density_g_mm3 = density_g_cm3 * 1e-3;
  const double r2 = base.radius_mm * base.radius_mm;
  return 0.5 * density_g_mm3 * std::numbers::pi * base.a_per_mm * r2 * r2;  // eq. 11
}

double base_centroid_height_mm(const BaseShape& base) {
  return 2.0 / 3.0 * base.height_mm();  // eq. 12
}

double righting_height_mm(const BaseShape& base) {
  assert(base.a_per_mm > 0.0 && "a flat base has no centre of curvature");
  return 0.5 / base.a_per_mm;  // eq. 8
}

double swing_amplitude_deg(const BaseShape& base) {
  return std::atan(2.0 * base.a_per_mm * base.radius_mm) * 180.0 / std::numbers::pi;  // eq. 20
}

Balance classify_balance(const BaseShape& base, double cm_height_mm, double limit_tolerance) {
  assert(limit_tolerance >= 0.0);
  const double margin_ratio = 2.0 * base.a_per_mm * cm_height_mm;
  if (std::abs(margin_ratio - 1.0) <= limit_tolerance) return Balance::kLimit;
  return margin_ratio > 1.0 ? Balance::kFalls : Balance::kRightsItself;
}

const char* to_string(Balance balance) {
  switch (balance) {
    case Balance::kRightsItself:
      return "rights itself";
    case Balance::kLimit:
      return "at the limit";
    case Balance::kFalls:
      return "falls";
  }
  return "?";
}

}  // namespace rolypoly::design
