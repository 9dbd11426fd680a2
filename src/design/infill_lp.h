#pragma once
// Phase 1 of the design (docs/design.md, "What replaces the paper's carving"): the real infill
// volume fraction of every region of U, chosen by a linear program so that the whole toy's
// centre of mass is on the axis and as low as possible. Pure function: no I/O.

#include <cstddef>
#include <vector>

#include "core/result.h"
#include "core/vec.h"
#include "mass/moments.h"

namespace rolypoly::design {

// How the linear-fractional objective (the centre of mass's height) becomes linear.
enum class FractionalMethod {
  // A few small LPs over the fractions themselves (column bounds, two axis rows), the
  // objective's ratio updated between them; each warm-starts from the last basis. Default:
  // measured the faster, and exact (it stops at the LP optimum of the ratio).
  kDinkelbach,
  // One LP in y = φ·s, s = 1/mass, with one bound row per region.
  kCharnesCooper,
};

struct InfillProblem {
  // Per region: volume (mm³) and first moments (mm⁴) of its sparse-infill interior, toy
  // frame (z is the axis). `second` is not used.
  std::vector<mass::Moments> region_volumes;
  mass::Moments movable_fixed_mass;  // g, g·mm: the parts that move with U (shell, socket, peg)
  mass::Moments base_fixed_mass;     // g, g·mm: L, which does not move
  double density_g_mm3 = 0.0;        // material density
  double min_fraction = 0.0;         // bounds on the real volume fraction φ of every region,
  double max_fraction = 1.0;         //   0 ≤ min_fraction ≤ max_fraction ≤ 1
  double axis_tolerance_mm = 0.01;   // the result's centre of mass is this close to the axis
  FractionalMethod method = FractionalMethod::kDinkelbach;
};

struct InfillSolution {
  std::vector<double> fractions;          // φ_i, per region
  Vec3 center_of_mass_mm = Vec3::Zero();  // whole toy, with U shifted
  // How U (its regions and its movable mass) was moved in x, y to put the centre of mass on
  // the axis when no fractions within the bounds could; zero when not needed.
  Vec2 shift_mm = Vec2::Zero();
  double total_mass_g = 0.0;
  std::size_t distinct_levels = 0;  // fractions that differ by more than 1e-6
  std::size_t lp_iterations = 0;    // simplex iterations, all LPs
  // The optimality certificate, from the LP's duals: regions whose centroid (U shifted) p has
  // fill_plane_normal·p < fill_plane_offset_mm are at max_fraction, those above it at
  // min_fraction; only regions on the plane may lie between. The normal is a unit vector
  // with a positive z; the plane passes through the centre of mass's height on the axis.
  Vec3 fill_plane_normal = Vec3::UnitZ();
  double fill_plane_offset_mm = 0.0;
};

// Minimises the centre of mass's height over φ_i ∈ [min_fraction, max_fraction] with the
// centre of mass on the axis, region i weighing density·φ_i·V_i. When no fractions reach the
// axis, takes the fractions that need the smallest shift of U (L1 norm), shifts U by it, and
// minimises the height again with U there.
// Errors: kInvalidArgument for bad bounds, densities or volumes; kInfeasible when U cannot
// be moved (it has no mass) and the centre of mass is off the axis; kInfeasible also if the
// LP solver fails.
Result<InfillSolution> solve_infill(const InfillProblem& problem);

}  // namespace rolypoly::design
