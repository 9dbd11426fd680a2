#pragma once
// Phase 2 of the design (paper §3.3, eq. 23): the base L = (a, r) under a fixed upper part U,
// found by a certified global optimisation. Pure function: no I/O.

#include <cstddef>

#include "core/result.h"
#include "design/base_shape.h"

namespace rolypoly::design {

// What Phase 2 needs to know of U (docs/design.md, "Parts and frame").
struct UpperPart {
  double mass_g = 0.0;                       // m_U, everything that sits on L's top
  double centroid_above_interface_mm = 0.0;  // c_U⁰, U's centre of mass above its flat bottom
  double footprint_radius_mm = 0.0;          // r_u, radius of U's footprint on the interface
  double height_mm = 0.0;                    // U's height above the interface (checked elsewhere)
  // U's density, g/cm³: eq. 23's first term prices L's volume at it (docs/materials.md).
  // 0: the base's own density, the paper's one-material case.
  double density_g_cm3 = 0.0;
};

// λ_S, λ_P, λ_D of eq. 23 (the paper's defaults, §4).
struct BaseWeights {
  double shape = 0.2;      // λ_S
  double stability = 0.2;  // λ_P
  double amplitude = 6.0;  // λ_D
};

struct BaseLimits {
  double max_radius_mm = 0.0;        // from the printer bed: half its smaller side minus a margin
  double max_total_height_mm = 0.0;  // L and U print separately: L's height a r² ≤ this
  double min_radius_mm = 5.0;
  double margin = 0.9;  // 2a·c_M ≤ margin (eq. 14 with a stability margin; 1 is the threshold)
  // L's height a r² ≥ this: a printable base of several layers. It also keeps the flat,
  // massless base (a → 0), the infimum of eq. 23 when λ_D = 0, out of the answer.
  double min_height_mm = 2.0;
};

// A fixed mass inside L on the axis that does not scale with L's shape: a weight in a pocket
// less the plastic its cavity removes (weight_pocket.h). The certificate needs mass_g ≥ 0 and
// moment_g_mm ≥ 0 (the mass at or above the floor); see the top of fit_base.cpp.
struct AxisMass {
  double mass_g = 0.0;
  double moment_g_mm = 0.0;  // mass × height of its centre above the floor, toy frame
};

struct BaseFit {
  BaseShape shape;
  double objective = 0.0;  // value of eq. 23 at shape
  // Eq. 23's first term: L's paraboloid over U, both priced at U's density (L's volume over U's
  // infill-weighted volume); m_L / m_U itself when both parts are one material.
  double mass_ratio = 0.0;
  double real_mass_ratio = 0.0;  // m_L / m_U with each part's own density (L's paraboloid)
  double shape_term = 0.0;       // S = (r_u − r)² / r_u²            (eq. 16)
  double stability_term = 0.0;   // P = c_M / (1/(2a) + a r²)        (eq. 17)
  double amplitude_term = 0.0;   // D = arccot(2ar), radians          (eq. 18)
  double cm_height_mm = 0.0;     // c_M of U on L (eq. 13)
  double margin_ratio = 0.0;     // 2a·c_M, ≤ limits.margin
  std::size_t evaluations = 0;   // point evaluations plus box bounds
  // Proven bound on objective − (global minimum over the feasible (a, r)): the optimiser's
  // lower bound on every part of the domain it has not excluded.
  double certified_gap = 0.0;
};

// Minimises eq. 23 over (a, r):
//   m_L/m_U + λ_S (r_u − r)²/r_u² + λ_P c_M/(1/(2a) + a r²) + λ_D arccot(2ar),
// with c_M from eq. 13 (c_U = c_U⁰ + a r²; m_L = ½ρπar⁴ at `density_g_cm3`, L's) and `extra`
// in L's mass and moment, subject to 2a·c_M ≤ margin and min_radius ≤ r ≤ max_radius,
// min_height ≤ a r² ≤ max_total_height. m_L in the first term is the paraboloid's plastic
// alone (`extra` would add a constant), priced at U's density when it differs
// (upper.density_g_cm3): the term counts the material a base costs, so that a denser base,
// which only lowers c_M, never costs more of it (docs/materials.md).
// Errors: kInvalidArgument for non-positive or non-finite inputs (margin must be in (0, 1],
// extra's mass and moment not negative); kInfeasible, saying what to change, when no (a, r)
// meets the constraints.
Result<BaseFit> fit_base(const UpperPart& upper, double density_g_cm3, const BaseWeights& weights,
                         const BaseLimits& limits, const AxisMass& extra = {});

}  // namespace rolypoly::design
