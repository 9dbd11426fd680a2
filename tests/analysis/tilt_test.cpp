#include "analysis/tilt.h"

#include <gtest/gtest.h>

#include <cmath>

#include "analysis/convex_hull.h"
#include "analysis/tolerance.h"
#include "analysis_fixtures.h"

namespace rolypoly::analysis {
namespace {

using namespace test_fixtures;
constexpr double kDeg = M_PI / 180.0;

TiltAnalysis tilt_of(const ToyModel& m, double azimuth_step = 1.0) {
  const ConvexHull hull = convex_hull(m.points);
  EXPECT_FALSE(hull.empty());
  TiltSettings s;
  s.azimuth_step_deg = azimuth_step;
  return analyse_tilt(m, hull, s);
}

TEST(TiltHull, SupportOfABoxIsItsFarthestCorner) {
  const mesh::TriangleMesh box = test::box_mesh(Vec3(-1, -2, -3), Vec3(1, 2, 3));
  const ConvexHull hull = convex_hull(box.vertices);
  ASSERT_EQ(hull.vertices.size(), 8u);
  for (const Vec3& n : {Vec3(1, 1, 1), Vec3(-1, 0.2, 0.1), Vec3(0.3, -1, -2)}) {
    const Support s = support(hull, n.normalized(), Vec3::Zero(), 0);
    double best = -1e9;
    for (const Vec3& p : box.vertices) best = std::max(best, p.dot(n.normalized()));
    EXPECT_NEAR(s.value, best, 1e-12);
  }
}

TEST(Tilt, BareParaboloidIsUprightStableIffItsCentreOfMassIsBelowOneOverTwoA) {
  const design::BaseShape shape{0.03, 20.0};
  const double R = 1 / (2 * shape.a_per_mm);
  for (double ratio : {0.90, 0.95, 1.05, 1.10}) {
    const ToyModel m = with_center_of_mass(bare_base(shape), Vec3(0, 0, ratio * R));
    const TiltAnalysis t = tilt_of(m, 10.0);
    EXPECT_EQ(t.upright, ratio < 1) << ratio << ": rests at " << t.rest_tilt_deg << "°";
    if (ratio > 1) {
      const double expected = std::atan(std::sqrt(4 * shape.a_per_mm * ratio * R - 2)) / kDeg;
      EXPECT_NEAR(t.rest_tilt_deg, expected, 0.1) << ratio;
      for (const TiltCurve& c : t.curves)
        EXPECT_NEAR(c.rest_tilt_deg, expected, 0.1) << c.azimuth_deg;
    }
  }
}

TEST(Tilt, TooFlatSolidBaseRestsTiltedBy39Point23Degrees) {
  // a = 0.04, r = 25 mm, solid PLA: c_M = ⅔ a r² = 16.67 mm > 1/(2a) = 12.5 mm.
  const design::BaseShape shape{0.04, 25.0};
  const TiltAnalysis t = tilt_of(bare_base(shape), 15.0);
  EXPECT_FALSE(t.upright);
  const double c = 2.0 / 3.0 * shape.height_mm();
  const double expected = std::atan(std::sqrt(4 * shape.a_per_mm * c - 2)) / kDeg;
  EXPECT_NEAR(expected, 39.23, 0.005);
  EXPECT_NEAR(t.rest_tilt_deg, expected, 0.1);
  for (const TiltCurve& curve : t.curves) EXPECT_NEAR(curve.rest_tilt_deg, expected, 0.1);
}

TEST(Tilt, ContactLeavesTheBareBaseAtTheRimAtAtan2ar) {
  const design::BaseShape shape{0.03, 20.0};
  const TiltAnalysis t = tilt_of(bare_base(shape));
  ASSERT_EQ(t.curves.size(), 360u);
  const double expected = std::atan(2 * shape.a_per_mm * shape.radius_mm) / kDeg;  // 50.19°
  EXPECT_NEAR(expected, 50.19, 0.005);
  for (const TiltCurve& c : t.curves) {
    EXPECT_EQ(c.leaves_to, ContactPart::kRim);
    EXPECT_NEAR(c.leaves_base_deg, expected, 0.06) << c.azimuth_deg;
  }
  EXPECT_EQ(t.min_leaves_base_to, ContactPart::kRim);
}

TEST(Tilt, BareBaseRightsItselfFromUpTo180DegreesMinusAtan3OverAr) {
  for (const design::BaseShape shape :
       {design::BaseShape{0.03, 20.0}, design::BaseShape{0.0292, 25.0}}) {
    const TiltAnalysis t = tilt_of(bare_base(shape), 5.0);
    const double ar = shape.a_per_mm * shape.radius_mm;
    const double expected = 180.0 - std::atan(3 / ar) / kDeg;
    EXPECT_TRUE(t.upright);
    for (const TiltCurve& c : t.curves) {
      EXPECT_NEAR(c.righting_tilt_deg, expected, 0.05) << ar << " at " << c.azimuth_deg;
      EXPECT_GT(c.barrier_mj, 0.0);
    }
    // The barrier is the lift of the centre of mass from upright to the pivot on the rim.
    const double c0 = 2.0 / 3.0 * shape.height_mm();
    const double theta = expected * kDeg;
    const double top =
        shape.radius_mm * std::sin(theta) - (shape.height_mm() - c0) * std::cos(theta);
    EXPECT_NEAR(t.curves[0].barrier_mm, top - c0, 1e-3);
  }
}

TEST(Tilt, SidewaysOffsetLeansItByX0OverTheMargin) {
  const design::BaseShape shape{0.03, 20.0};
  const double R = 1 / (2 * shape.a_per_mm), c = 0.8 * R, x0 = 0.2;
  const ToyModel m = with_center_of_mass(bare_base(shape, 0.03, 180), Vec3(x0, 0, c));
  const TiltAnalysis t = tilt_of(m, 30.0);
  const double estimate = x0 / (R - c) / kDeg;  // 3.44°
  EXPECT_NEAR(t.rest_tilt_deg, estimate, 0.05 * estimate);
  EXPECT_LT(std::min(t.rest_azimuth_deg, 360.0 - t.rest_azimuth_deg), 1.0);
  EXPECT_TRUE(t.rest_tilt_deg > 1.0 && !t.upright);
  // Along the offset's meridian the curve goes down first, and the opposite one up.
  EXPECT_GT(t.curves[0].rest_tilt_deg, 3.0);
  EXPECT_LT(t.curves[6].rest_tilt_deg, 0.5);
}

TEST(Tilt, WideUpperPartEndsTheSwingBeforeTheRim) {
  // U, a disc of radius 30 mm on a base of rim radius 20 mm: U's edge (30, h) meets the
  // floor when the floor is the tangent to the parabola through it: a x² − 60 a x + h = 0.
  const design::BaseShape shape{0.03, 20.0};
  const ToyModel m = base_with_cylinder(shape, 30.0, 10.0);
  const TiltAnalysis t = tilt_of(m, 5.0);
  const double a = shape.a_per_mm, h = shape.height_mm();
  const double x = (60 * a - std::sqrt(3600 * a * a - 4 * a * h)) / (2 * a);
  const double expected = std::atan(2 * a * x) / kDeg;  // 24.6°, not atan(2ar) = 50.2°
  EXPECT_TRUE(t.upright);
  EXPECT_EQ(t.min_leaves_base_to, ContactPart::kUpper);
  EXPECT_NEAR(t.min_leaves_base_deg, expected, 0.15);
  for (const TiltCurve& c : t.curves) {
    EXPECT_EQ(c.leaves_to, ContactPart::kUpper);
    EXPECT_LT(c.righting_tilt_deg, 180.0 - std::atan(3 / (a * shape.radius_mm)) / kDeg);
  }
  // The narrow one swings to the rim.
  const TiltAnalysis narrow = tilt_of(base_with_cylinder(shape, 15.0, 10.0), 30.0);
  EXPECT_EQ(narrow.min_leaves_base_to, ContactPart::kRim);
  EXPECT_NEAR(narrow.min_leaves_base_deg, std::atan(2 * a * shape.radius_mm) / kDeg, 0.06);
  EXPECT_GT(narrow.min_righting_tilt_deg, t.min_righting_tilt_deg);
}

}  // namespace
}  // namespace rolypoly::analysis
