// The PrusaSlicer flavour: its structure read back with pugixml, then the real
// prusa-slicer slicing it as is, and the modifier landing where it was placed.
#include "slicer/prusa_project.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <map>
#include <set>

#include "gcode/measure.h"
#include "slicer/plate_fixture.h"
#include "slicer/slicer_test_support.h"
#include "support/run_command.h"
#include "threemf/threemf_reader.h"

namespace rolypoly::slicer {
namespace {

namespace fs = std::filesystem;
using namespace test_support;

std::map<std::string, std::string> metadata_of(const pugi::xml_node& node, const char* type) {
  std::map<std::string, std::string> m;
  for (pugi::xml_node e : node.children("metadata"))
    if (std::string(e.attribute("type").value()) == type)
      m[e.attribute("key").value()] = e.attribute("value").value();
  return m;
}

TEST(PrusaProject, ModelHasVersionAndOneSharedMeshPerObject) {
  const Plate plate = test_fixture::cube_plate();
  const std::string bytes = *prusa_project_bytes(plate);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(zip_entry(bytes, "3D/3dmodel.model").c_str()));
  const pugi::xml_node model = doc.child("model");
  EXPECT_STREQ(model.attribute("unit").value(), "millimeter");
  EXPECT_STREQ(
      model.find_child_by_attribute("metadata", "name", "slic3rpe:Version3mf").text().get(), "1");
  std::vector<pugi::xml_node> objects;
  for (pugi::xml_node o : model.child("resources").children("object")) objects.push_back(o);
  ASSERT_EQ(objects.size(), 2u);
  // U: its own 12 triangles then the modifier's 12, in one <mesh>, indices global.
  const pugi::xml_node mesh = objects[0].child("mesh");
  EXPECT_EQ(std::distance(mesh.children("mesh").begin(), mesh.children("mesh").end()), 0);
  std::size_t vertices = 0, triangles = 0, max_index = 0;
  for (pugi::xml_node v : mesh.child("vertices").children("vertex")) (void)v, ++vertices;
  for (pugi::xml_node t : mesh.child("triangles").children("triangle")) {
    ++triangles;
    for (const char* a : {"v1", "v2", "v3"})
      max_index = std::max<std::size_t>(max_index, t.attribute(a).as_ullong());
  }
  EXPECT_EQ(vertices, 16u);
  EXPECT_EQ(triangles, 24u);
  EXPECT_EQ(max_index, 15u);
  // Identity build transforms: the placement is in the vertices.
  for (pugi::xml_node item : model.child("build").children("item"))
    EXPECT_STREQ(item.attribute("transform").value(), "1 0 0 0 1 0 0 0 1 0 0 0");
  // Read back by our own reader: the first object's vertices are the plate's.
  auto read = threemf::read_3mf_objects(bytes, "toy.3mf");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  ASSERT_EQ(read->size(), 2u);
  const mesh::BoundingBox b = mesh::bounding_box((*read)[1].mesh);
  EXPECT_NEAR(b.min.z(), 0.0, 1e-9);
  EXPECT_NEAR(b.max.z(), test_fixture::kH, 1e-9);
}

TEST(PrusaProject, ConfigGivesSettingsAndModifierVolumes) {
  const Plate plate = test_fixture::cube_plate();
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(
      zip_entry(*prusa_project_bytes(plate), "Metadata/Slic3r_PE_model.config").c_str()));
  std::vector<pugi::xml_node> objects;
  for (pugi::xml_node o : doc.child("config").children("object")) objects.push_back(o);
  ASSERT_EQ(objects.size(), 2u);
  const auto upper = metadata_of(objects[0], "object");
  EXPECT_EQ(upper.at("name"), "upper");
  EXPECT_EQ(upper.at("fill_density"), "15%");
  EXPECT_EQ(upper.at("fill_pattern"), "gyroid");
  EXPECT_EQ(upper.at("perimeters"), "2");
  EXPECT_EQ(upper.at("top_solid_layers"), "5");
  EXPECT_EQ(upper.at("bottom_solid_layers"), "4");
  EXPECT_EQ(upper.at("layer_height"), "0.2");
  std::vector<pugi::xml_node> volumes;
  for (pugi::xml_node v : objects[0].children("volume")) volumes.push_back(v);
  ASSERT_EQ(volumes.size(), 2u);
  EXPECT_EQ(volumes[0].attribute("firstid").as_int(), 0);
  EXPECT_EQ(volumes[0].attribute("lastid").as_int(), 11);
  EXPECT_EQ(volumes[1].attribute("firstid").as_int(), 12);
  EXPECT_EQ(volumes[1].attribute("lastid").as_int(), 23);
  EXPECT_EQ(metadata_of(volumes[0], "volume").at("volume_type"), "ModelPart");
  const auto modifier = metadata_of(volumes[1], "volume");
  EXPECT_EQ(modifier.at("volume_type"), "ParameterModifier");
  EXPECT_EQ(modifier.at("fill_density"), "80%");
  const auto base = metadata_of(objects[1], "object");
  EXPECT_EQ(base.at("fill_density"), "100%");
  EXPECT_EQ(base.at("fill_pattern"), "rectilinear");
  EXPECT_EQ(
      std::distance(objects[1].children("volume").begin(), objects[1].children("volume").end()), 1);
}

TEST(PrusaProject, SameBytesEachTime) {
  EXPECT_EQ(*prusa_project_bytes(test_fixture::cube_plate()),
            *prusa_project_bytes(test_fixture::cube_plate()));
}

TEST(PrusaProject, PatternPrusaSlicerLacksIsAnError) {
  EXPECT_FALSE(
      prusa_project_bytes(test_fixture::cube_plate(test_fixture::print_profile("voronoi"))).ok());
}

// The real slicer, on the file as is: the modifier's half of U gets far more sparse
// infill than the other half, the objects stay where the plate put them, and the
// per-object settings beat the command line's.
TEST(PrusaProject, PrusaSlicerSlicesItAsIsWithTheModifierInPlace) {
  if (!have_program("prusa-slicer")) GTEST_SKIP() << "prusa-slicer is not installed";
  test::TempDir dir;
  const Plate plate = test_fixture::cube_plate(test_fixture::print_profile("rectilinear"));
  write_text(dir.file("toy.3mf"), *prusa_project_bytes(plate));
  const std::string gcode = dir.file("toy.gcode");
  const int rc = run_shell(
      "prusa-slicer --export-gcode --dont-arrange --bed-shape 0x0,250x0,250x210,0x210 "
      "--first-layer-height 0.2 --fill-density 50% --perimeters 5 -o '" +
      gcode + "' '" + dir.file("toy.3mf") + "' > '" + dir.file("log.txt") + "' 2>&1");
  ASSERT_EQ(rc, 0) << read_text(dir.file("log.txt"));
  const PlateObject& u = plate.objects[0];
  const mesh::BoundingBox bu = mesh::bounding_box(u.mesh),
                          bl = mesh::bounding_box(plate.objects[1].mesh);
  gcode::ReadOptions o;
  const double split = 12.0;  // the modifier covers U's lower half (plate z < 12)
  o.region_of = gcode::box_classifier(
      {{bu.min - Vec3(1, 1, 1), Vec3(bu.max.x() + 1, bu.max.y() + 1, split), 0},
       {Vec3(bu.min.x() - 1, bu.min.y() - 1, split), bu.max + Vec3(1, 1, 1), 1},
       {bl.min - Vec3(1, 1, 1), bl.max + Vec3(1, 1, 1), 2}});
  auto r = gcode::measure_gcode(gcode, o);
  ASSERT_TRUE(r.ok()) << r.error().describe();
  ASSERT_EQ(r->by_region.size(), 3u);
  const auto sparse = static_cast<std::size_t>(gcode::FeatureClass::kSparseInfill);
  const double dense = r->by_region[0][sparse].volume.zeroth,
               light = r->by_region[1][sparse].volume.zeroth;
  EXPECT_GT(dense, 3.0 * light) << dense << " vs " << light;
  EXPECT_GT(light, 0.0);
  // Nothing outside the parts' boxes: --dont-arrange kept the placement.
  EXPECT_NEAR(gcode::model_sum(r->outside_regions).volume.zeroth, 0.0, 1.0);
  // L is solid (PrusaSlicer 2.5 still labels 100 % rectilinear "Internal infill"): its
  // volume is near the solid paraboloid's ½πar⁴.
  const double solid_base = 0.5 * M_PI * test_fixture::kA * std::pow(test_fixture::kR, 4);
  EXPECT_NEAR(gcode::model_sum(r->by_region[2]).volume.zeroth / solid_base, 1.0, 0.08);
  // U's walls: 2 perimeters from the object, not the command line's 5. A 24 mm cube's
  // 2 perimeters of 0.45 mm take about 4 × 24 × 0.9 × 24 mm³ ≈ 2070 mm³.
  const auto wall = static_cast<std::size_t>(gcode::FeatureClass::kWall);
  const double walls = r->by_region[0][wall].volume.zeroth + r->by_region[1][wall].volume.zeroth;
  EXPECT_NEAR(walls / (4 * 24 * 0.9 * 24), 1.0, 0.2) << walls;
}

}  // namespace
}  // namespace rolypoly::slicer

namespace rolypoly::slicer {
namespace {

using namespace test_support;

// PrusaSlicer's own re-export (--export-3mf) of our file still has the modifier as a
// ParameterModifier with its density, and the objects' settings.
TEST(PrusaProject, PrusaSlicerReexportKeepsTheModifiersAndDensities) {
  if (!have_program("prusa-slicer")) GTEST_SKIP() << "prusa-slicer is not installed";
  test::TempDir dir;
  write_text(dir.file("toy.3mf"), *prusa_project_bytes(test_fixture::cube_plate()));
  const int rc = run_shell("prusa-slicer --export-3mf --dont-arrange -o '" + dir.file("again.3mf") +
                           "' '" + dir.file("toy.3mf") + "' > '" + dir.file("log.txt") + "' 2>&1");
  ASSERT_EQ(rc, 0) << read_text(dir.file("log.txt"));
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(
      zip_entry(read_text(dir.file("again.3mf")), "Metadata/Slic3r_PE_model.config").c_str()));
  std::vector<std::map<std::string, std::string>> objects, volumes;
  for (pugi::xml_node o : doc.child("config").children("object")) {
    std::map<std::string, std::string> m;
    for (pugi::xml_node e : o.children("metadata"))
      m[e.attribute("key").value()] = e.attribute("value").value();
    objects.push_back(m);
    for (pugi::xml_node v : o.children("volume")) {
      std::map<std::string, std::string> vm;
      for (pugi::xml_node e : v.children("metadata"))
        vm[e.attribute("key").value()] = e.attribute("value").value();
      volumes.push_back(vm);
    }
  }
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(objects[0]["fill_density"], "15%");
  EXPECT_EQ(objects[0]["perimeters"], "2");
  EXPECT_EQ(objects[1]["fill_density"], "100%");
  ASSERT_EQ(volumes.size(), 3u);
  EXPECT_EQ(volumes[1]["volume_type"], "ParameterModifier");
  EXPECT_EQ(volumes[1]["fill_density"], "80%");
}

}  // namespace
}  // namespace rolypoly::slicer
