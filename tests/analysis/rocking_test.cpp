#include "analysis/rocking.h"

#include <gtest/gtest.h>

#include <cmath>

#include "analysis/convex_hull.h"
#include "analysis_fixtures.h"

namespace rolypoly::analysis {
namespace {

using namespace test_fixtures;
constexpr double kDeg = M_PI / 180.0;

TEST(Rocking, SmallSwingPeriodIsThePendulumFormulaWithin2Percent) {
  const design::BaseShape shape{0.03, 20.0};
  const ToyModel m = base_with_cylinder(shape, 12.0, 8.0);  // c_M below 1/(2a) = 16.7 mm
  ASSERT_LT(m.whole.center_of_mass_mm.z(), 1 / (2 * shape.a_per_mm));
  const ConvexHull hull = convex_hull(m.points);
  RockingSettings s;
  s.push_tilt_deg = 2.0;
  s.damping_ratio = 0.0;
  s.duration_s = 5.0;
  const Rocking r = simulate_rocking(m, hull, s);
  ASSERT_GT(r.formula_period_s, 0.0);
  ASSERT_GT(r.period_s, 0.0);
  EXPECT_NEAR(r.period_s / r.formula_period_s, 1.0, 0.02)
      << r.period_s << " s vs " << r.formula_period_s << " s";
  EXPECT_NEAR(r.linear_period_s / r.formula_period_s, 1.0, 0.02);
  EXPECT_NEAR(r.max_tilt_deg, 2.0, 0.1);
  EXPECT_FALSE(r.fell_over);
}

TEST(Rocking, LightDampingSettlesItUpright) {
  const design::BaseShape shape{0.03, 20.0};
  const ToyModel m = base_with_cylinder(shape, 12.0, 8.0);
  const Rocking r = simulate_rocking(m, convex_hull(m.points), RockingSettings{});
  EXPECT_GT(r.settle_time_s, 0.5);
  EXPECT_LT(r.settle_time_s, 10.0);
  EXPECT_NEAR(r.final_tilt_deg, 0.0, 0.5);
  EXPECT_NEAR(r.max_tilt_deg, 15.0, 1.0);
  EXPECT_EQ(r.time_s.size(), r.tilt_deg.size());
  EXPECT_GT(r.time_s.size(), 1000u);
}

TEST(Rocking, JustBelowTheThresholdItRightsItself) {
  const design::BaseShape shape{0.03, 20.0};
  const double R = 1 / (2 * shape.a_per_mm);
  const ToyModel m = with_center_of_mass(bare_base(shape), Vec3(0, 0, 0.97 * R));
  RockingSettings s;
  s.start_tilt_deg = 5.0;
  s.push_tilt_deg = 0.0;
  s.damping_ratio = 0.1;
  s.duration_s = 20.0;
  const Rocking r = simulate_rocking(m, convex_hull(m.points), s);
  EXPECT_NEAR(r.final_tilt_deg, 0.0, 0.5);
  EXPECT_NEAR(r.rest_tilt_deg, 0.0, 0.1);
}

TEST(Rocking, JustAboveTheThresholdItRestsTilted) {
  const design::BaseShape shape{0.03, 20.0};
  const double R = 1 / (2 * shape.a_per_mm), c = 1.03 * R;
  const ToyModel m = with_center_of_mass(bare_base(shape), Vec3(0, 0, c));
  RockingSettings s;
  s.start_tilt_deg = 0.5;
  s.push_tilt_deg = 0.0;
  s.damping_ratio = 0.1;
  s.duration_s = 20.0;
  const Rocking r = simulate_rocking(m, convex_hull(m.points), s);
  const double expected = std::atan(std::sqrt(4 * shape.a_per_mm * c - 2)) / kDeg;  // 13.8°
  EXPECT_NEAR(std::abs(r.final_tilt_deg), expected, 0.3);
  EXPECT_EQ(r.formula_period_s, 0.0);
}

}  // namespace
}  // namespace rolypoly::analysis
