#pragma once
// Verification of the final toy from its actual meshes and densities (docs/design.md, "Checks of
// the whole toy"): what the report says about why it rights itself.

#include "design/base_shape.h"
#include "mass/mass_properties.h"
#include "mass/moments.h"

namespace rolypoly::design {

struct ToyCheck {
  mass::MassProperties whole, upper, base;  // g, mm, g·mm² (inertia about each centre of mass)
  double righting_height_mm = 0.0;          // R = 1/(2a)
  double margin_mm = 0.0;                   // R − c_M
  double margin_ratio = 0.0;                // 2a·c_M
  double off_axis_mm = 0.0;                 // |(c_x, c_y)|
  double lean_deg = 0.0;                    // rest lean from the off-axis error, x0 / (R − c_M)
  double lean_per_0_1mm_deg = 0.0;          // lean that 0.1 mm of sideways error would cause
  // ... when U alone is 0.1 mm off (glued off the axis): it moves the centre of mass by
  // 0.1 mm × m_U / M, so a heavier base makes the same glue error lean the toy less.
  double lean_per_0_1mm_glue_deg = 0.0;
  double stability_term = 0.0;  // P = c_M / (1/(2a) + a r²)
  double shape_term = 0.0;      // S = (r_u − r)² / r_u²
  double amplitude_term = 0.0;  // D = arccot(2ar), radians
  double amplitude_deg = 0.0;   // atan(2ar)
  Balance balance = Balance::kFalls;
  bool rights_itself() const { return balance == Balance::kRightsItself; }
};

// Mass moments (g, about the toy frame's origin: floor z = 0, base vertex at the origin).
ToyCheck check_toy(const mass::Moments& upper_mass, const mass::Moments& base_mass,
                   const BaseShape& shape, double footprint_radius_mm);

}  // namespace rolypoly::design
