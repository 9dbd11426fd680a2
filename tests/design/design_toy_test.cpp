#include "design/design_toy.h"

#include <gtest/gtest.h>

#include "mass/mass_properties.h"
#include "support/design_settings.h"
#include "support/solids.h"

namespace rolypoly::design {
namespace {

Result<Design> design_of(const mesh::TriangleMesh& solid, const DesignSettings& settings) {
  Result<PreparedUpper> upper = prepare_upper(solid, {});
  if (!upper) return upper.error();
  return design_toy(*upper, settings);
}

TEST(DesignToy, SymmetricShapeStaysOnTheAxisAndRightsItself) {
  const mesh::TriangleMesh cylinder = test::cylinder_mesh(15.0, 0.0, 60.0, 96);
  Result<Design> d = design_of(cylinder, test::pla_settings());
  ASSERT_TRUE(d) << d.error().describe();
  EXPECT_TRUE(d->check.rights_itself()) << to_string(d->check.balance);
  EXPECT_LT(d->check.off_axis_mm, 0.01);
  EXPECT_LE(d->check.margin_ratio, 0.9 + 1e-6);
  EXPECT_NEAR(d->shift_mm.norm(), 0.0, 1e-9);
  // The optimum fills below a plane: few distinct levels, not one per cell.
  EXPECT_LE(d->levels.size(), 5u);
  EXPECT_GE(d->levels.size(), 1u);
}

TEST(DesignToy, AsymmetricShapeIsBroughtOntoTheAxis) {
  // A tower with a heavy arm sticking out to +x: uniform infill would lean it.
  const mesh::TriangleMesh tower = test::box_mesh(Vec3(-10, -10, 0), Vec3(10, 10, 50));
  const mesh::TriangleMesh arm = test::box_mesh(Vec3(10, -5, 30), Vec3(25, 5, 40));
  Result<Design> d = design_of(test::merged(tower, arm), test::pla_settings());
  ASSERT_TRUE(d) << d.error().describe();
  EXPECT_LT(d->check.off_axis_mm, 0.01);
  EXPECT_TRUE(d->check.rights_itself());
  // The arm side is made lighter than the other: some region on +x is at the minimum.
  ASSERT_GE(d->levels.size(), 2u);
}

TEST(DesignToy, VerificationMatchesTheMeshesAndDensities) {
  const mesh::TriangleMesh cylinder = test::cylinder_mesh(12.0, 0.0, 50.0, 96);
  const DesignSettings settings = test::pla_settings();
  Result<Design> d = design_of(cylinder, settings);
  ASSERT_TRUE(d) << d.error().describe();
  const double rho = settings.material.density_g_cm3 / 1000.0;
  // Base: solid, straight from its mesh.
  EXPECT_NEAR(d->check.base.mass_g, rho * mass::solid_moments(d->base_toy).zeroth, 1e-9);
  // Upper: between its all-sparse and all-solid masses.
  const double solid_u = rho * mass::solid_moments(d->upper_toy).zeroth;
  EXPECT_LT(d->check.upper.mass_g, solid_u);
  EXPECT_GT(d->check.upper.mass_g, rho * d->shell_volume_mm3);
  EXPECT_NEAR(d->shell_volume_mm3 + d->infill_volume_mm3, d->upper_volume_mm3,
              1e-6 * d->upper_volume_mm3);
}

TEST(DesignToy, HalvingTheCellSizeMovesTheCentreOfMassLessThanFiveHundredthsOfAMillimetre) {
  const mesh::TriangleMesh tower = test::box_mesh(Vec3(-10, -10, 0), Vec3(10, 10, 48));
  const mesh::TriangleMesh arm = test::box_mesh(Vec3(10, -5, 28), Vec3(22, 5, 38));
  const mesh::TriangleMesh shape = test::merged(tower, arm);
  DesignSettings coarse = test::pla_settings();
  coarse.lattice_mm = 0.5;
  coarse.cell_mm = 4.0;
  DesignSettings fine = coarse;
  fine.cell_mm = 2.0;
  Result<Design> a = design_of(shape, coarse);
  Result<Design> b = design_of(shape, fine);
  ASSERT_TRUE(a && b);
  const Vec3 ca = a->check.whole.center_of_mass_mm, cb = b->check.whole.center_of_mass_mm;
  EXPECT_LT((ca - cb).norm(), 0.05) << "coarse " << ca.transpose() << " fine " << cb.transpose();
}

TEST(DesignToy, DesignsSharingUsModelAreTheDesignsMadeWithout) {
  const mesh::TriangleMesh tower = test::box_mesh(Vec3(-10, -10, 0), Vec3(10, 10, 40));
  const mesh::TriangleMesh arm = test::box_mesh(Vec3(10, -5, 25), Vec3(20, 5, 32));
  Result<PreparedUpper> upper = prepare_upper(test::merged(tower, arm), {});
  ASSERT_TRUE(upper) << upper.error().describe();
  const DesignSettings s = test::pla_settings();
  Result<UpperModel> model = model_upper(*upper, s);
  ASSERT_TRUE(model) << model.error().describe();
  // Another margin limit shares the model; another layer height does not.
  DesignSettings tighter = s;
  tighter.margin = 0.8;
  EXPECT_TRUE(models_upper_for(*model, tighter, *upper));
  DesignSettings finer = s;
  finer.print.layer_height_mm = 0.1;
  EXPECT_FALSE(models_upper_for(*model, finer, *upper));
  for (const DesignSettings& settings : {s, tighter}) {
    Result<Design> shared = design_toy(*upper, settings, *model);
    Result<Design> alone = design_toy(*upper, settings);
    ASSERT_TRUE(shared && alone);
    EXPECT_EQ(shared->check.whole.mass_g, alone->check.whole.mass_g);
    EXPECT_EQ(shared->check.whole.center_of_mass_mm, alone->check.whole.center_of_mass_mm);
    EXPECT_EQ(shared->cell_fraction, alone->cell_fraction);
    EXPECT_EQ(shared->upper.mesh.triangles.size(), upper->mesh.triangles.size());
  }
}

}  // namespace
}  // namespace rolypoly::design
