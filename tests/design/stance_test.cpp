// The one classification of how a toy comes to rest (design/stance.h), shared by the design's
// verdict and the printed toy's.

#include "design/stance.h"

#include <gtest/gtest.h>

#include <cmath>

#include "design/base_shape.h"
#include "mass/moments.h"

namespace rolypoly::design {
namespace {

// A point mass of 10 g at height z and x0 off the axis on a bare base of a = 0.02 /mm
// (R = 25 mm), r = 20 mm, light: the base weighs 1 g at its centroid.
ToyCheck point_toy(double z_mm, double x0_mm) {
  const BaseShape base{0.02, 20.0};
  mass::Moments upper;
  upper.zeroth = 10.0;
  upper.first = 10.0 * Vec3(x0_mm, 0.0, z_mm);
  upper.second = 10.0 * Vec3(x0_mm, 0.0, z_mm) * Vec3(x0_mm, 0.0, z_mm).transpose();
  mass::Moments lower;
  lower.zeroth = 1.0;
  lower.first = Vec3(0.0, 0.0, base_centroid_height_mm(base));
  lower.second = lower.first * lower.first.transpose();
  return check_toy(upper, lower, base, 10.0);
}

TEST(Stance, BelowTheRightingPointOnTheAxisItRightsItself) {
  const ToyCheck c = point_toy(15.0, 0.0);
  EXPECT_EQ(stance_of(c), Stance::kRightsItself);
  EXPECT_EQ(to_string(stance_of(c)), "rights itself");
}

TEST(Stance, OffTheAxisItLeansByAtanOfTheOffsetOverTheMargin) {
  // About 1.9° with the base's light mass: more than the default 1.5°, less than 3°.
  const ToyCheck c = point_toy(15.0, 0.35);
  EXPECT_NEAR(c.lean_deg, std::atan(c.off_axis_mm / c.margin_mm) * 180.0 / M_PI, 0.05);
  EXPECT_EQ(stance_of(c), Stance::kLeans);
  EXPECT_EQ(to_string(Stance::kLeans), "rights itself but leans");
  EXPECT_EQ(stance_of(c, 3.0), Stance::kRightsItself);
}

TEST(Stance, AtOrAboveTheRightingPointItFallsWhateverTheLean) {
  EXPECT_EQ(stance_of(point_toy(30.0, 0.0)), Stance::kFalls);
  EXPECT_EQ(stance_of(point_toy(30.0, 0.0), 90.0), Stance::kFalls);
  EXPECT_EQ(to_string(Stance::kFalls), "does not right itself");
}

}  // namespace
}  // namespace rolypoly::design
