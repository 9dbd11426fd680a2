#include "mesh/plane_cut.h"

#include <gtest/gtest.h>

#include "mass/mass_properties.h"
#include "support/solids.h"

namespace rolypoly::mesh {
namespace {

TEST(PlaneCut, CutCubeKeepsTheUpperVolumeAndIsClosed) {
  const TriangleMesh cube = test::box_mesh(Vec3(-5, -5, 0), Vec3(5, 5, 10));
  Result<PlaneCut> cut = cut_below(cube, 3.0);
  ASSERT_TRUE(cut) << cut.error().describe();
  const mass::Moments m = mass::solid_moments(cut->upper);
  EXPECT_NEAR(m.zeroth, 700.0, 1e-6);
  EXPECT_NEAR(m.centroid().z(), 6.5, 1e-6);
  EXPECT_NEAR(cut->cap_area_mm2, 100.0, 1e-6);
  EXPECT_NEAR(cut->cap_centroid_mm.norm(), 0.0, 1e-9);
  EXPECT_EQ(cut->loops.size(), 1u);
}

TEST(PlaneCut, HoleInTheCapRemovesItsPrism) {
  const TriangleMesh cube = test::box_mesh(Vec3(-5, -5, 0), Vec3(5, 5, 10));
  const std::vector<Vec2> hole = {Vec2(-1, -1), Vec2(-1, 1), Vec2(1, 1), Vec2(1, -1)};
  Result<PlaneCut> cut = cut_below(cube, 3.0, {hole});
  ASSERT_TRUE(cut) << cut.error().describe();
  EXPECT_NEAR(cut->cap_area_mm2, 96.0, 1e-6);
}

TEST(PlaneCut, SphereCutThroughItsEquatorIsAHemisphere) {
  const TriangleMesh sphere = test::uv_sphere(10.0, 128, 64);
  Result<PlaneCut> cut = cut_below(sphere, 0.0);
  ASSERT_TRUE(cut) << cut.error().describe();
  const mass::Moments m = mass::solid_moments(cut->upper);
  const double half = 2.0 / 3.0 * M_PI * 1000.0;
  EXPECT_NEAR(m.zeroth / half, 1.0, 2e-3);
  EXPECT_NEAR(m.centroid().z(), 3.75, 0.02);  // 3R/8
}

TEST(PlaneCut, PlaneAboveTheSolidIsAnError) {
  const TriangleMesh cube = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  Result<PlaneCut> cut = cut_below(cube, 2.0);
  ASSERT_FALSE(cut);
  EXPECT_EQ(cut.error().code, ErrorCode::kInvalidMesh);
}

}  // namespace
}  // namespace rolypoly::mesh
