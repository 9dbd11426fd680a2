#pragma once
// How much to scale the sparse infill of each design cell of U so that the printed toy's
// centre of mass comes back onto the axis and under a height, changing as little material
// as possible and no cell by more than ±max_change (README, "Inside the slicer": ±15 %, never walls
// or skins).
//
// With d_c = s_c − 1, cell c's deposit w_c (g) and first moment g_c (g·mm, toy frame), the
// toy's mass and moment become M + Σ d_c w_c and F + Σ d_c g_c. One LP:
//   minimise  K_t·t + K_u·u + Σ |d_c| w_c / M
//   |F_x + Σ d_c g_cx| ≤ t·M,  |F_y + Σ d_c g_cy| ≤ t·M          (t: sideways error, mm)
//   F_z + Σ d_c g_cz − z_max (M + Σ d_c w_c) ≤ u·M                 (u: height over z_max, mm)
//   −max_change ≤ d_c ≤ max_change
// K_t = 10⁴ and K_u = 10² per mm rank the goals: the axis first (an off-axis centre of mass
// makes the toy lean), then the height (above the limit it still rights itself, with less
// margin), then the least material changed; the plan is the smallest change that reaches
// the best centre of mass the bounds allow. Using M for
// the sideways rows' mass (not M + Σ d w) errs by under 1 % of t: the re-measured file, not
// this prediction, is what the report states.

#include <vector>

#include "core/result.h"
#include "core/vec.h"
#include "mass/moments.h"

namespace rolypoly::postprocess {

struct CellDeposit {  // Σ over moves of share × move moments, toy frame
  double volume_mm3 = 0.0;
  Vec3 first_mm4 = Vec3::Zero();
};

struct CorrectionGoal {
  double max_change = 0.15;  // |s_c − 1| ≤ this
  double max_height_mm = 1e9;
};

struct CorrectionPlan {
  std::vector<double> scale;  // per grid cell, 1 where unchanged
  double predicted_mass_g = 0.0;
  Vec3 predicted_com_mm = Vec3::Zero();
  std::size_t cells_changed = 0;
  double largest_change = 0.0;     // max |s_c − 1|
  double material_change_g = 0.0;  // Σ d_c w_c
};

// `toy` is the whole printed toy's mass moments (g, g·mm about the toy origin); `cells` is
// indexed by grid cell. Errors: kInvalidArgument for bad inputs, kInfeasible if the LP
// solver fails (the LP itself is always feasible: t and u are free to grow).
Result<CorrectionPlan> plan_correction(const mass::Moments& toy,
                                       const std::vector<CellDeposit>& cells, double density_g_mm3,
                                       const CorrectionGoal& goal);

}  // namespace rolypoly::postprocess
