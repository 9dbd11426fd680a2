#pragma once
// Tilt in every direction (docs/design.md, "Checks of the whole toy"). Resting on the floor with
// body direction n pointing down, the toy's centre of mass C stands at the height
// h(n) = max over the convex hull H of (p − C)·n: the support function of H about C. The
// potential energy is m g h(n), so along each meridian n(θ, φ) = (sin θ cos φ, sin θ sin φ,
// −cos θ) the curve h(θ) says where the toy rests (minima), from how far it rights itself
// (the first maximum), and which part touches the floor on the way (the support point).

#include <vector>

#include "analysis/convex_hull.h"
#include "analysis/toy_model.h"

namespace rolypoly::analysis {

inline constexpr double kGravity_mm_s2 = 9806.65;

// Energy (mJ) to lift m grams by dh millimetres: m g dh.
inline double energy_mj(double mass_g, double dh_mm) {
  return mass_g * dh_mm * kGravity_mm_s2 * 1e-6;
}

struct TiltSettings {
  double azimuth_step_deg = 1.0;   // meridians: 0, step, … < 360
  double tilt_step_deg = 1.0;      // samples: 0, step, … 180
  double upright_limit_deg = 1.0;  // rest tilts below this count as upright (facets, lean)
};

struct TiltCurve {
  double azimuth_deg = 0.0;
  std::vector<double> height_mm;     // h at tilt k·step: the centre of mass above the floor
  std::vector<ContactPart> contact;  // what touches the floor there
  double rest_tilt_deg = 0.0;        // first minimum from upright along this meridian
  double righting_tilt_deg = 180.0;  // first maximum beyond it: released below, it comes back
  double leaves_base_deg = 180.0;    // where the contact passes from the dome to the rim or U
  ContactPart leaves_to = ContactPart::kBase;  // kRim, kUpper, or kBase when it never leaves
  double barrier_mm = 0.0;                     // h(righting) − h(rest)
  double barrier_mj = 0.0;                     // m g barrier_mm
};

struct TiltAnalysis {
  double tilt_step_deg = 1.0;
  std::vector<TiltCurve> curves;  // one per azimuth
  std::size_t hull_vertices = 0;
  double upright_height_mm = 0.0;  // h straight down
  // Where it comes to rest from upright (descent on the sphere of directions, not one meridian).
  double rest_tilt_deg = 0.0;
  double rest_azimuth_deg = 0.0;
  double rest_height_mm = 0.0;
  bool upright = true;  // rest_tilt_deg < upright_limit_deg
  // The worst meridian for each figure.
  double min_righting_tilt_deg = 180.0, min_righting_azimuth_deg = 0.0;
  double min_leaves_base_deg = 180.0, min_leaves_base_azimuth_deg = 0.0;
  ContactPart min_leaves_base_to = ContactPart::kBase;
  double min_barrier_mj = 0.0, min_barrier_azimuth_deg = 0.0;
};

// Preconditions: hull = convex_hull(model.points); model.whole.mass_g > 0; the steps divide
// 360° and 180°.
TiltAnalysis analyse_tilt(const ToyModel& model, const ConvexHull& hull,
                          const TiltSettings& settings = {});

// Body direction pointing at the floor after tilting by tilt_rad towards azimuth_rad.
Vec3 down_direction(double tilt_rad, double azimuth_rad);

}  // namespace rolypoly::analysis
