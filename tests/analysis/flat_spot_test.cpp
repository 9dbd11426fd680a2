#include <gtest/gtest.h>

#include <cmath>

#include "analysis/flat_spots.h"
#include "analysis_fixtures.h"

namespace rolypoly::analysis {
namespace {

using namespace test_fixtures;

TEST(FlatSpot, LayeredTipIsAFlatOfRadiusRootTOverA) {
  const design::BaseShape shape{0.03, 20.0};
  const FlatSpots f = analyse_flat_spots(fine_base(shape), shape, {0.05, 180}, 0.9 * 16.6667, 0.2);
  EXPECT_NEAR(f.layer_flat_radius_mm, std::sqrt(0.2 / 0.03), 1e-12);  // 2.58 mm
  const MeridianPolygon steps = layered_meridian(shape, 0.2);
  EXPECT_NEAR(steps[1].x(), std::sqrt(0.2 / 0.03), 1e-12);
  EXPECT_EQ(steps[1].y(), 0.0);
}

TEST(FlatSpot, StallGrowsLikeFacetAngleTimesROverTwiceTheMargin) {
  const design::BaseShape shape{0.03, 20.0};
  const double R = 1 / (2 * shape.a_per_mm);
  for (double facet : {0.05, 0.1, 0.25})
    for (double ratio : {0.8, 0.9, 0.95}) {
      const double estimate = facet * R / (2 * (R - ratio * R));
      const double exact = stall_tilt_deg(tessellated_meridian(shape, {facet, 360}), ratio * R);
      // Flats sit at odd multiples of half a facet: the exact stall is the last one below
      // the estimate.
      EXPECT_LE(exact, estimate + 1e-9) << facet << "° at 2a·c_M = " << ratio;
      EXPECT_GE(exact, estimate - 1.01 * facet) << facet << "° at 2a·c_M = " << ratio;
    }
}

TEST(FlatSpot, FinerTessellationKeepsTheStallUnderOneDegree) {
  const design::BaseShape shape{0.03, 20.0};
  const double c = 0.95 / (2 * shape.a_per_mm);
  const design::BaseTessellation coarse;  // 0.25°: stalls about 2.5° at this margin
  const FlatSpots f =
      analyse_flat_spots(fine_base(shape, coarse.max_facet_angle_deg, 360), shape, coarse, c, 0.2);
  EXPECT_FALSE(f.facets_ok);
  EXPECT_GT(f.facet_stall_deg, 1.0);
  EXPECT_NEAR(f.facet_angle_deg, 0.25, 0.02);
  EXPECT_NEAR(f.facet_stall_estimate_deg, 2.5, 0.3);
  EXPECT_LT(f.tessellation.max_facet_angle_deg, coarse.max_facet_angle_deg);
  EXPECT_LT(stall_tilt_deg(tessellated_meridian(shape, f.tessellation), c), 1.0);
}

TEST(FlatSpot, LayerTerracesNeedALargerMarginAndSayWhichOne) {
  const design::BaseShape shape{0.03, 20.0};
  const double R = 1 / (2 * shape.a_per_mm);
  const FlatSpots f = analyse_flat_spots(fine_base(shape), shape, {0.05, 180}, 0.9 * R, 0.2);
  EXPECT_FALSE(f.layers_ok);
  EXPECT_GT(f.layer_stall_deg, 1.0);
  ASSERT_GT(f.layer_margin_needed, 0.0);
  EXPECT_LT(f.layer_margin_needed, 0.9);
  const MeridianPolygon steps = layered_meridian(shape, 0.2);
  EXPECT_LT(stall_tilt_deg(steps, f.layer_margin_needed * R * 0.999), 1.0);
  EXPECT_GE(stall_tilt_deg(steps, f.layer_margin_needed * R * 1.01), 1.0);
}

}  // namespace
}  // namespace rolypoly::analysis
