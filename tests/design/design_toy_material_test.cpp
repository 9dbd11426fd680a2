// A material for each part (docs/materials.md): the design's mass model, Phase 2, Phase 1, the
// check and the tolerance model each use U's and L's own density.
#include <gtest/gtest.h>

#include "analysis/tolerance.h"
#include "design/design_toy.h"
#include "design/orientation.h"
#include "mass/mass_properties.h"
#include "mesh/mesh_reader.h"
#include "mesh/validate.h"
#include "support/design_settings.h"
#include "support/solids.h"

namespace rolypoly::design {
namespace {

mesh::TriangleMesh tower_with_arm() {
  return test::merged(test::box_mesh(Vec3(-10, -10, 0), Vec3(10, 10, 50)),
                      test::box_mesh(Vec3(10, -5, 30), Vec3(24, 5, 40)));
}

print_model::Material copper_fill() {
  print_model::Material m;
  m.id = "copperfill";
  m.name = "colorFabb copperFill";
  m.density_g_cm3 = 3.9;
  m.extrusion_multiplier = 1.15;
  return m;
}

print_model::Material foaming_pla() {
  print_model::Material m;
  m.id = "lw_pla";
  m.name = "foaming PLA";
  m.density_g_cm3 = 1.21;
  m.extrusion_multiplier = 0.6;
  return m;
}

Result<Design> design_of(const mesh::TriangleMesh& solid, const DesignSettings& s) {
  Result<PreparedUpper> upper = prepare_upper(solid, {});
  if (!upper) return upper.error();
  return design_toy(*upper, s);
}

// U's mass from its shell and levels (volume sums), L's from its mesh: a second computation of
// the check's moments, each part at its own printed density.
void expect_part_masses(const Design& d, double upper_g_cm3, double base_g_cm3) {
  double upper_volume = d.shell_volume_mm3;
  for (const InfillLevel& l : d.levels) upper_volume += l.fraction * l.infill_volume_mm3;
  EXPECT_NEAR(d.check.upper.mass_g, upper_g_cm3 / 1000 * upper_volume, 1e-6 * d.check.upper.mass_g);
  EXPECT_NEAR(d.check.base.mass_g, base_g_cm3 / 1000 * mass::solid_moments(d.base_toy).zeroth,
              1e-9 * d.check.base.mass_g);
  EXPECT_DOUBLE_EQ(d.upper_density_g_cm3, upper_g_cm3);
  EXPECT_DOUBLE_EQ(d.base_density_g_cm3, base_g_cm3);
}

TEST(DesignToyMaterial, EachPartWeighsAtItsOwnPrintedDensity) {
  DesignSettings s = test::pla_settings();
  s.base_material = copper_fill();
  Result<Design> d = design_of(tower_with_arm(), s);
  ASSERT_TRUE(d) << d.error().describe();
  expect_part_masses(*d, 1.24, 3.9 * 1.15);
  EXPECT_TRUE(d->check.rights_itself());
  EXPECT_LT(d->check.off_axis_mm, 0.01);
  EXPECT_LE(d->check.margin_ratio, s.margin + 1e-6);

  s.material = foaming_pla();
  Result<Design> light = design_of(tower_with_arm(), s);
  ASSERT_TRUE(light) << light.error().describe();
  expect_part_masses(*light, 1.21 * 0.6, 3.9 * 1.15);
}

TEST(DesignToyMaterial, AHeavierBaseIsNeverWorseByEquation23AndBuysSwingAndMargin) {
  const DesignSettings pla = test::pla_settings();
  DesignSettings copper = pla;
  copper.base_material = copper_fill();
  for (const mesh::TriangleMesh& shape :
       {tower_with_arm(), test::cylinder_mesh(12.0, 0.0, 50.0, 96)}) {
    Result<Design> a = design_of(shape, pla), b = design_of(shape, copper);
    ASSERT_TRUE(a && b);
    EXPECT_LE(b->base_fit.objective, a->base_fit.objective + 1e-9);
    EXPECT_GT(b->check.amplitude_deg, a->check.amplitude_deg);
    // The heavier base carries more of the toy's mass: a sideways error of U moves the centre
    // of mass less.
    EXPECT_GT(b->check.base.mass_g / b->check.whole.mass_g,
              a->check.base.mass_g / a->check.whole.mass_g);
    // The first term of eq. 23 prices L's volume at U's density; the real ratio is heavier.
    EXPECT_NEAR(b->base_fit.real_mass_ratio, b->base_fit.mass_ratio * 3.9 * 1.15 / 1.24, 1e-9);
  }
}

TEST(DesignToyMaterial, ToleranceModelWeighsUsCellsAndLsShapeAtTheirOwnDensities) {
  DesignSettings s = test::pla_settings();
  s.material = foaming_pla();
  s.base_material = copper_fill();
  Result<Design> d = design_of(tower_with_arm(), s);
  ASSERT_TRUE(d) << d.error().describe();
  const analysis::ToleranceModel m = analysis::tolerance_model(*d);
  EXPECT_NEAR(m.base_density_g_mm3, 3.9 * 1.15e-3, 1e-9);
  EXPECT_NEAR(m.upper_density_g_mm3, 1.21 * 0.6e-3, 1e-12);
  double cells_g = 0, expected_g = 0;
  for (const analysis::ToleranceModel::Cell& c : m.cells) cells_g += c.infill_mass_g;
  for (const InfillLevel& l : d->levels)
    expected_g += 1.21 * 0.6e-3 * l.fraction * l.infill_volume_mm3;
  EXPECT_NEAR(cells_g, expected_g, 1e-9 * expected_g);
  // With no error at all the model is the design: its lean is the design's.
  analysis::ToleranceSettings none;
  none.samples = 10;
  none.infill_level_error = none.infill_cell_error = none.density_error = 0;
  none.glue_offset_mm = none.base_curvature_error = none.base_radius_error_mm = 0;
  const analysis::ToleranceResult r = analysis::analyse_tolerance(m, none);
  EXPECT_NEAR(r.all.mean_lean_deg, r.nominal_lean_deg, 1e-9);
  EXPECT_EQ(r.all.probability, 1.0);
}

// The subset of the matrix (tests/bench/material_bench.cpp runs all clean shared meshes at 40,
// 80 and 120 mm): the bundled Spot at 40 and 80 mm, on the shipped profiles' densities.
TEST(DesignToyMaterial, MetalFilledBasesNeverMakeSpotWorseThanPlaAloneByEquation23) {
  const std::filesystem::path source = ROLYPOLY_SOURCE_DIR;
  Result<mesh::TriangleMesh> soup = mesh::read_mesh(source / "examples" / "spot.stl");
  ASSERT_TRUE(soup);
  const mesh::ValidatedMesh valid = mesh::validate_and_repair(std::move(*soup));
  const DesignSettings pla = test::pla_settings();
  std::vector<print_model::Material> bases;
  for (const char* id : {"iron_pla", "copperfill"}) {
    Result<print_model::Material> m =
        print_model::load_material(source / "profiles" / "materials" / (std::string(id) + ".json"));
    ASSERT_TRUE(m);
    m->id = id;
    bases.push_back(*m);
  }
  for (double height : {40.0, 80.0}) {
    OrientOptions o;
    o.up = UpAxis::kPosY;
    o.height_mm = height;
    Result<OrientedMesh> oriented = orient_and_scale(valid.mesh, o);
    ASSERT_TRUE(oriented);
    Result<PreparedUpper> upper = prepare_upper(oriented->mesh, {});
    ASSERT_TRUE(upper);
    Result<Design> reference = design_toy(*upper, pla);
    ASSERT_TRUE(reference) << reference.error().describe();
    for (const print_model::Material& base : bases) {
      SCOPED_TRACE(base.id + " at " + std::to_string(height) + " mm");
      DesignSettings s = pla;
      s.base_material = base;
      Result<Design> d = design_toy(*upper, s);
      ASSERT_TRUE(d) << d.error().describe();
      EXPECT_TRUE(d->check.rights_itself());
      EXPECT_LE(d->base_fit.objective,
                reference->base_fit.objective + d->base_fit.certified_gap + 1e-9);
      EXPECT_GT(d->check.amplitude_deg, reference->check.amplitude_deg);
    }
  }
}

}  // namespace
}  // namespace rolypoly::design
