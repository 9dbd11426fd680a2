#include "postprocess/correction.h"

#include <gtest/gtest.h>

namespace rolypoly::postprocess {
namespace {

constexpr double kRho = 0.00124;  // g/mm³

// A toy of 100 g with its centre of mass at (x0, 0, z0) and two infill cells of 1000 mm³
// (1.24 g) at x = ±20 mm, height zc.
struct TwoCells {
  mass::Moments toy;
  std::vector<CellDeposit> cells;
  TwoCells(double x0, double z0, double zc = 10.0) {
    toy.zeroth = 100.0;
    toy.first = Vec3(100.0 * x0, 0.0, 100.0 * z0);
    cells = {{1000.0, Vec3(-20000.0, 0.0, 1000.0 * zc)}, {1000.0, Vec3(20000.0, 0.0, 1000.0 * zc)}};
  }
};

TEST(Correction, BringsTheCentreOfMassBackOntoTheAxisWithTheLeastChange) {
  TwoCells t(0.05, 30.0);  // 5 g·mm off; a cell's full lever is 24.8 g·mm
  auto plan = plan_correction(t.toy, t.cells, kRho, {});
  ASSERT_TRUE(plan) << plan.error().message;
  EXPECT_NEAR(plan->predicted_com_mm.x(), 0.0, 1e-9);
  // Adding at −x and removing at +x cost the same per g·mm: 5/24.8 of a cell changes in all.
  const double d_minus = plan->scale[0] - 1.0, d_plus = plan->scale[1] - 1.0;
  EXPECT_NEAR(std::abs(d_minus) + std::abs(d_plus), 5.0 / 24.8, 1e-6);
  EXPECT_GE(d_minus, 0.0);
  EXPECT_LE(d_plus, 0.0);
  EXPECT_LE(plan->largest_change, 0.15 + 1e-12);
}

TEST(Correction, StopsAtTheBoundsAndSaysHowFarItGot) {
  TwoCells t(0.2, 30.0);  // 20 g·mm: beyond ±15 % of both cells (2 × 0.15 × 24.8 = 7.44)
  auto plan = plan_correction(t.toy, t.cells, kRho, {});
  ASSERT_TRUE(plan);
  EXPECT_NEAR(plan->scale[0], 1.15, 1e-9);
  EXPECT_NEAR(plan->scale[1], 0.85, 1e-9);
  EXPECT_NEAR(plan->predicted_com_mm.x(), (20.0 - 7.44) / 100.0, 1e-9);
}

TEST(Correction, LowersATooHighCentreOfMassByAddingLowInfill) {
  TwoCells t(0.0, 30.0, 5.0);
  CorrectionGoal goal;
  goal.max_height_mm = 29.95;  // needs d ≥ 5 / 61.9 = 0.081 on both cells
  auto plan = plan_correction(t.toy, t.cells, kRho, goal);
  ASSERT_TRUE(plan);
  EXPECT_NEAR(plan->predicted_com_mm.x(), 0.0, 1e-9);
  EXPECT_NEAR(plan->predicted_com_mm.z(), 29.95, 1e-9);  // and no lower: least material
  EXPECT_GT(plan->material_change_g, 0.0);
  EXPECT_NEAR(plan->scale[0], plan->scale[1], 1e-9);  // symmetric: the axis stays
}

TEST(Correction, ChangesNothingWhenNothingIsWrongAndRejectsBadInput) {
  TwoCells t(0.0, 30.0);
  auto plan = plan_correction(t.toy, t.cells, kRho, {});
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->cells_changed, 0u);
  mass::Moments empty;
  EXPECT_FALSE(plan_correction(empty, t.cells, kRho, {}));
  CorrectionGoal bad;
  bad.max_change = 1.5;
  EXPECT_FALSE(plan_correction(t.toy, t.cells, kRho, bad));
}

}  // namespace
}  // namespace rolypoly::postprocess
