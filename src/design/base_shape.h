#pragma once
// The base L: a solid paraboloid of revolution z = a(x² + y²), 0 ≤ z ≤ a r², vertex at the
// origin (docs/design.md, "Parts and frame"). Closed forms of the paper's §3.1–3.2.

namespace rolypoly::design {

struct BaseShape {
  double a_per_mm = 0.0;   // curvature coefficient a of z = a(x² + y²), 1/mm
  double radius_mm = 0.0;  // rim radius r, mm

  double height_mm() const { return a_per_mm * radius_mm * radius_mm; }  // h = a r², eq. 9
};

// Mass (g) of the solid paraboloid, m_L = ½ ρ π a r⁴ (eq. 11); ρ in g/cm³.
double base_mass_g(const BaseShape& base, double density_g_cm3);

// Height (mm) of its centroid above the vertex, c_L = ⅔ a r² (eq. 12).
double base_centroid_height_mm(const BaseShape& base);

// Height R = 1/(2a) (mm) of the centre of curvature at the vertex: the toy rights itself
// while its centre of mass is on the axis and below it (eq. 8). Precondition: a > 0.
double righting_height_mm(const BaseShape& base);

// Tilt (degrees) at which the rim edge reaches the floor, atan(2ar) (eqs. 18–20).
double swing_amplitude_deg(const BaseShape& base);

enum class Balance { kRightsItself, kLimit, kFalls };

// Classifies a toy whose centre of mass is on the axis at cm_height_mm by the margin
// 2a·c_M against 1 (eq. 8): kLimit when |2a·c_M − 1| ≤ limit_tolerance (a toy within that
// fraction of the threshold stalls on the slightest flat spot), kFalls above, kRightsItself
// below. Precondition: limit_tolerance ≥ 0.
Balance classify_balance(const BaseShape& base, double cm_height_mm,
                         double limit_tolerance = 0.005);

const char* to_string(Balance balance);

}  // namespace rolypoly::design
