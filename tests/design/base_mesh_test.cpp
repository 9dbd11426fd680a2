#include "design/base_mesh.h"

#include <gtest/gtest.h>

#include "mass/mass_properties.h"

namespace rolypoly::design {
namespace {

TEST(BaseMesh, MatchesTheClosedFormMassAndCentroid) {
  const BaseShape shape{0.03, 20.0};
  Result<mesh::TriangleMesh> m = base_mesh(shape, std::nullopt);
  ASSERT_TRUE(m) << m.error().describe();
  const mass::MassProperties p = mass::mass_properties(mass::solid_moments(*m), 1.24);
  EXPECT_NEAR(p.mass_g / base_mass_g(shape, 1.24), 1.0, 1e-4);
  EXPECT_NEAR(p.center_of_mass_mm.z(), base_centroid_height_mm(shape), 1e-3);
  EXPECT_NEAR(p.center_of_mass_mm.head<2>().norm(), 0.0, 1e-9);
}

TEST(BaseMesh, PegAddsItsCylinderOnTop) {
  const BaseShape shape{0.03, 20.0};
  Result<mesh::TriangleMesh> plain = base_mesh(shape, std::nullopt);
  Result<mesh::TriangleMesh> pegged = base_mesh(shape, PegOnBase{Vec2(2, 1), 3.0, 4.0});
  ASSERT_TRUE(plain && pegged);
  const double peg = 0.5 * 64 * 9.0 * std::sin(2 * M_PI / 64) * 4.0;
  EXPECT_NEAR(mass::solid_moments(*pegged).zeroth - mass::solid_moments(*plain).zeroth, peg, 1e-6);
  EXPECT_NEAR(mesh::bounding_box(*pegged).max.z(), shape.height_mm() + 4.0, 1e-9);
}

TEST(BaseMesh, NoFacetTiltsMoreThanTheTessellationAngle) {
  const BaseShape shape{0.05, 15.0};
  BaseTessellation t;
  t.max_facet_angle_deg = 0.5;
  Result<mesh::TriangleMesh> m = base_mesh(shape, std::nullopt, t);
  ASSERT_TRUE(m);
  // The first ring: the flat spot at the vertex spans at most the tessellation angle.
  const double rho1 = m->vertices[1].head<2>().norm();
  EXPECT_LE(std::atan(2 * shape.a_per_mm * rho1) * 180 / M_PI, 0.5 + 1e-9);
}

}  // namespace
}  // namespace rolypoly::design
