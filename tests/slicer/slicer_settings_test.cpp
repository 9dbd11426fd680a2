#include "slicer/slicer_settings.h"

#include <gtest/gtest.h>

#include "slicer/plate.h"
#include "slicer/plate_fixture.h"

namespace rolypoly::slicer {
namespace {

std::string value_of(const Settings& s, const std::string& key) {
  for (const auto& [k, v] : s)
    if (k == key) return v;
  return "<absent>";
}

TEST(Slicer, PatternsMapToEachSlicersNames) {
  EXPECT_EQ(*prusa_fill_pattern("gyroid"), "gyroid");
  EXPECT_EQ(*prusa_fill_pattern("lines"), "rectilinear");
  EXPECT_EQ(*prusa_fill_pattern("grid"), "grid");
  EXPECT_EQ(*cura_infill_pattern("rectilinear"), "lines");
  EXPECT_EQ(*cura_infill_pattern("cubic"), "cubic");
  EXPECT_EQ(cura_infill_pattern("honeycomb").error().code, ErrorCode::kUnsupported);
  EXPECT_EQ(prusa_fill_pattern("voronoi").error().code, ErrorCode::kInvalidArgument);
}

TEST(Slicer, PercentTextHasAtMostTwoDecimals) {
  EXPECT_EQ(percent_text(37.6), "37.6%");
  EXPECT_EQ(percent_text(100.0), "100%");
  EXPECT_EQ(percent_text(12.3456), "12.35%");
  EXPECT_EQ(percent_text(10.0), "10%");
  EXPECT_EQ(number_text(0.45), "0.45");
}

// fdmprinter.def.json 4.13: infill_line_width × 100 / density × factor.
TEST(Slicer, CuraLineDistanceFollowsTheDefinitionFormula) {
  EXPECT_DOUBLE_EQ(cura_infill_line_distance_mm("lines", 0.4, 20), 2.0);
  EXPECT_DOUBLE_EQ(cura_infill_line_distance_mm("gyroid", 0.45, 10), 4.5);
  EXPECT_DOUBLE_EQ(cura_infill_line_distance_mm("grid", 0.4, 20), 4.0);
  EXPECT_DOUBLE_EQ(cura_infill_line_distance_mm("cubic", 0.4, 20), 6.0);
  EXPECT_DOUBLE_EQ(cura_infill_line_distance_mm("triangles", 0.4, 20), 6.0);
  EXPECT_DOUBLE_EQ(cura_infill_line_distance_mm("quarter_cubic", 0.4, 20), 4.0);
  EXPECT_DOUBLE_EQ(cura_infill_line_distance_mm("lightning", 0.4, 20), 3.2);
  EXPECT_DOUBLE_EQ(cura_infill_line_distance_mm("lines", 0.4, 0), 0.0);
}

TEST(Slicer, PrusaObjectSettingsCarryTheShellTheMassModelAssumed) {
  print_model::PrintProfile p = test_fixture::print_profile("grid");
  p.perimeters = 3;
  p.top_layers = 6;
  p.bottom_layers = 5;
  const Settings s = *prusa_object_settings(p, 22.5);
  EXPECT_EQ(value_of(s, "perimeters"), "3");
  EXPECT_EQ(value_of(s, "top_solid_layers"), "6");
  EXPECT_EQ(value_of(s, "bottom_solid_layers"), "5");
  EXPECT_EQ(value_of(s, "layer_height"), "0.2");
  EXPECT_EQ(value_of(s, "fill_pattern"), "grid");
  EXPECT_EQ(value_of(s, "fill_density"), "22.5%");
  EXPECT_EQ(value_of(s, "infill_extrusion_width"), "0.45");
  // PrusaSlicer refuses sparse patterns at 100 %.
  EXPECT_EQ(value_of(*prusa_object_settings(p, 100), "fill_pattern"), "rectilinear");
  EXPECT_EQ(value_of(prusa_modifier_settings(100), "fill_pattern"), "rectilinear");
  // One solid infill in every layer of a solid region, no seams against its skins.
  EXPECT_EQ(value_of(*prusa_object_settings(p, 100), "solid_infill_every_layers"), "1");
  EXPECT_EQ(value_of(prusa_modifier_settings(100), "solid_infill_every_layers"), "1");
  EXPECT_EQ(value_of(prusa_modifier_settings(37.6), "fill_pattern"), "<absent>");
}

TEST(Slicer, CuraEngineSettingsHaveEveryDerivedValue) {
  const print_model::PrintProfile p = test_fixture::print_profile("grid");
  const Settings s = *cura_mesh_settings(p, 20);
  EXPECT_EQ(value_of(s, "infill_line_distance"), "4.5");
  EXPECT_EQ(value_of(s, "infill_sparse_thickness"), "0.2");
  EXPECT_EQ(value_of(s, "wall_line_count"), "2");
  EXPECT_EQ(value_of(s, "infill_line_width"), "0.45");
  const Settings m = *cura_infill_mesh_settings(p, 80);
  EXPECT_EQ(value_of(m, "infill_mesh"), "true");
  EXPECT_EQ(value_of(m, "wall_line_count"), "0");
  EXPECT_EQ(value_of(m, "top_layers"), "0");
  EXPECT_EQ(value_of(m, "infill_line_distance"), "1.125");
  // The Cura application evaluates its own formulas: no derived value is pinned.
  const Settings app = *cura_infill_mesh_settings(p, 80, CuraReader::kCuraApp);
  EXPECT_EQ(value_of(app, "infill_mesh"), "True");
  EXPECT_EQ(value_of(app, "infill_line_distance"), "<absent>");
  const Settings g = cura_global_settings(p, test_fixture::printer_profile());
  EXPECT_EQ(value_of(g, "machine_width"), "250");
  EXPECT_EQ(value_of(g, "layer_height_0"), "0.2");
}

TEST(Slicer, PlateStandsBothPartsOnTheBedSideBySide) {
  const Plate plate = test_fixture::cube_plate();
  ASSERT_EQ(plate.objects.size(), 2u);
  const PlateObject& u = plate.objects[0];
  const PlateObject& l = plate.objects[1];
  EXPECT_EQ(u.name, "upper");
  EXPECT_DOUBLE_EQ(u.fill_percent, 15.0);  // most infill volume
  ASSERT_EQ(u.modifiers.size(), 1u);
  EXPECT_DOUBLE_EQ(u.modifiers[0].nominal_percent, 80.0);
  EXPECT_DOUBLE_EQ(l.fill_percent, 100.0);
  EXPECT_TRUE(l.modifiers.empty());
  const mesh::BoundingBox bu = mesh::bounding_box(u.mesh), bl = mesh::bounding_box(l.mesh);
  EXPECT_NEAR(bu.min.z(), 0.0, 1e-9);
  EXPECT_NEAR(bl.min.z(), 0.0, 1e-9);
  EXPECT_NEAR(bl.max.z(), test_fixture::kH, 1e-9);
  EXPECT_GE(bl.min.x() - bu.max.x(), 10.0 - 1e-9);
  EXPECT_NEAR(bu.min.x() + bl.max.x(), 250.0, 1e-9);  // the pair centred
  EXPECT_TRUE(check_fits_bed(plate).ok());
  // The transform maps the toy frame to the plate: U's cut face corner.
  EXPECT_NEAR((u.toy_to_plate.apply(Vec3(-12, -12, test_fixture::kH)) - bu.min).norm(), 0.0, 1e-9);
  EXPECT_NEAR((u.toy_to_plate.apply_inverse(bu.min) - Vec3(-12, -12, test_fixture::kH)).norm(), 0.0,
              1e-9);
  // L's flat top is on the bed and its vertex up: a proper rotation.
  EXPECT_NEAR(l.toy_to_plate.rotation.determinant(), 1.0, 1e-12);
  EXPECT_NEAR(l.toy_to_plate.apply(Vec3::Zero()).z(), test_fixture::kH, 1e-9);
}

TEST(Slicer, PlateTooLargeForTheBedIsInfeasible) {
  Plate plate = test_fixture::cube_plate();
  plate.printer.bed_x_mm = 40;
  EXPECT_EQ(check_fits_bed(plate).error().code, ErrorCode::kInfeasible);
  plate = test_fixture::cube_plate();
  plate.printer.max_height_mm = 20;
  EXPECT_EQ(check_fits_bed(plate).error().code, ErrorCode::kInfeasible);
}

}  // namespace
}  // namespace rolypoly::slicer
