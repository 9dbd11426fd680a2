#pragma once
// Rocking (docs/design.md, "Checks of the whole toy"): the rigid toy rolling without slipping on
// the floor, in the vertical plane of one azimuth (planar: no spin about the vertical, no
// precession; friction is taken to be always enough). With h(θ) the support function of the
// hull about the centre of mass along that plane (θ < 0: the opposite azimuth), the contact
// point is the instantaneous centre of rotation, |C − P|² = h² + h′², and
//   J(θ) θ̈ + ½ J′(θ) θ̇² + m g h′(θ) = −b θ̇,   J = I_c + m (h² + h′²),
// with light viscous damping b set from a damping ratio at the rest position. For small
// swings about upright this is the pendulum of period 2π √((I_c + m c_M²) / (m g (R − c_M))).

#include <optional>
#include <vector>

#include "analysis/convex_hull.h"
#include "analysis/toy_model.h"

namespace rolypoly::analysis {

struct RockingSettings {
  double azimuth_deg = 0.0;              // the plane of rocking
  double push_tilt_deg = 15.0;           // the push gives the energy to reach this tilt (undamped)
  std::optional<double> start_tilt_deg;  // released here (with the push); default: at rest
  double damping_ratio = 0.03;           // of critical, at the rest position
  double duration_s = 10.0;
  double step_s = 1e-4;            // RK4 step
  double sample_s = 0.005;         // output spacing
  double settle_band_deg = 0.5;    // settled: within this of the rest tilt from then on
  double profile_step_deg = 0.05;  // h(θ) table spacing
  double smoothing_deg = 0.25;     // Gaussian smoothing of h over the facets (σ)
};

struct Rocking {
  double azimuth_deg = 0.0;
  double inertia_g_mm2 = 0.0;    // I_c about the horizontal axis normal to the plane
  double rest_tilt_deg = 0.0;    // of the smoothed profile, nearest upright
  double push_rad_s = 0.0;       // initial angular speed
  double damping_g_mm2_s = 0.0;  // b
  std::vector<double> time_s;
  std::vector<double> tilt_deg;
  double period_s = 0.0;             // measured: mean spacing of the first upward crossings
  double linear_period_s = 0.0;      // 2π √(J(θ_r) / (m g h″(θ_r))) of the profile
  double formula_period_s = 0.0;     // 2π √((I_c + m c_M²) / (m g (R − c_M))), 0 if R ≤ c_M
  double settle_time_s = -1.0;       // −1: not settled (nor extrapolated)
  bool settle_extrapolated = false;  // past the duration: from the swings' decay rate
  double max_tilt_deg = 0.0;
  double final_tilt_deg = 0.0;
  bool fell_over = false;  // ended more than 10° from where it started
};

// Preconditions: hull = convex_hull(model.points); settings positive where they are spans.
Rocking simulate_rocking(const ToyModel& model, const ConvexHull& hull,
                         const RockingSettings& settings = {});

}  // namespace rolypoly::analysis
