// A filament for each part in the slicer files (docs/materials.md): the structure of both 3MF
// flavours, then the real prusa-slicer and CuraEngine slicing them, each part at its own
// filament's flow and, in PrusaSlicer, on its own extruder with its temperatures.
#include <gtest/gtest.h>

#include <cctype>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>

#include "gcode/measure.h"
#include "mesh/write_stl.h"
#include "slicer/cura_project.h"
#include "slicer/plate_fixture.h"
#include "slicer/prusa_project.h"
#include "slicer/slice_job.h"
#include "slicer/slicer_test_support.h"
#include "support/run_command.h"
#include "support/solids.h"

namespace rolypoly::slicer {
namespace {

namespace fs = std::filesystem;
using namespace test_support;

print_model::Material pla() {
  print_model::Material m;
  m.id = "pla";
  m.name = "PLA";
  m.density_g_cm3 = 1.24;
  m.nozzle_temperature_c = 210;
  m.first_layer_nozzle_temperature_c = 215;
  m.bed_temperature_c = m.first_layer_bed_temperature_c = 60;
  return m;
}

print_model::Material copper() {
  print_model::Material m = pla();
  m.id = "copperfill";
  m.name = "colorFabb copperFill";
  m.density_g_cm3 = 3.9;
  m.extrusion_multiplier = 1.15;
  m.nozzle_temperature_c = 220;
  m.first_layer_nozzle_temperature_c = 225;
  m.abrasive = true;
  m.print_note = "abrasive: hardened nozzle";
  return m;
}

Plate plate_with(const print_model::Material& upper, const print_model::Material& base) {
  Plate p = test_fixture::cube_plate(test_fixture::print_profile("rectilinear"));
  p.objects[0].material = upper;
  p.objects[1].material = base;
  return p;
}

std::map<std::string, std::string> object_metadata(const std::string& config_xml, int object) {
  pugi::xml_document doc;
  EXPECT_TRUE(doc.load_string(config_xml.c_str()));
  std::map<std::string, std::string> m;
  int i = 0;
  for (pugi::xml_node o : doc.child("config").children("object"))
    if (i++ == object)
      for (pugi::xml_node e : o.children("metadata"))
        m[e.attribute("key").value()] = e.attribute("value").value();
  return m;
}

TEST(PartMaterials, OneFilamentAtFullFlowWritesNoProjectConfig) {
  const Plate plate = plate_with(pla(), pla());
  EXPECT_FALSE(plate.carries_materials());
  const std::string bytes = *prusa_project_bytes(plate);
  EXPECT_TRUE(zip_entry(bytes, "Metadata/Slic3r_PE.config").empty());
  EXPECT_EQ(
      object_metadata(zip_entry(bytes, "Metadata/Slic3r_PE_model.config"), 0).count("extruder"),
      0u);
  EXPECT_EQ(zip_entry(*cura_project_bytes(plate), "3D/3dmodel.model").find("material_flow"),
            std::string::npos);
}

TEST(PartMaterials, TwoFilamentsGetAnExtruderEachWithTheirSettings) {
  const Plate plate = plate_with(pla(), copper());
  ASSERT_TRUE(plate.parts_differ_in_material());
  const std::string bytes = *prusa_project_bytes(plate);
  const std::string config = zip_entry(bytes, "Metadata/Slic3r_PE_model.config");
  EXPECT_EQ(object_metadata(config, 0)["extruder"], "1");
  EXPECT_EQ(object_metadata(config, 1)["extruder"], "2");
  const std::string project = zip_entry(bytes, "Metadata/Slic3r_PE.config");
  for (const char* line : {"; filament_density = 1.24,3.9\n", "; extrusion_multiplier = 1,1.15\n",
                           "; temperature = 210,220\n", "; first_layer_temperature = 215,225\n",
                           "; nozzle_diameter = 0.4,0.4\n", "; filament_type = PLA;PLA\n",
                           "; filament_settings_id = \"PLA\";\"colorFabb copperFill\"\n",
                           "; wipe_tower = 0\n", "; bed_shape = 0x0,250x0,250x210,0x210\n"})
    EXPECT_NE(project.find(line), std::string::npos) << line << project;
  // Cura: each part's flow on it and on U's infill meshes, and the note on temperatures.
  const std::string model = zip_entry(*cura_project_bytes(plate), "3D/3dmodel.model");
  EXPECT_NE(model.find("rolypoly:material_base"), std::string::npos);
  EXPECT_NE(model.find("temperature and density per extruder"), std::string::npos);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(model.c_str()));
  std::map<std::string, std::string> flow;  // object name → cura:material_flow
  for (pugi::xml_node o : doc.child("model").child("resources").children("object"))
    for (pugi::xml_node m : o.child("metadatagroup").children("metadata"))
      if (std::string(m.attribute("name").value()) == "cura:material_flow")
        flow[o.attribute("name").value()] = m.text().get();
  EXPECT_EQ(flow["base"], "115");
  EXPECT_EQ(flow.count("upper"), 0u);  // PLA: 100 %, nothing to say
}

TEST(PartMaterials, OneFilamentAtAnotherFlowGetsOneExtruder) {
  const Plate plate = plate_with(copper(), copper());
  EXPECT_FALSE(plate.parts_differ_in_material());
  EXPECT_TRUE(plate.carries_materials());
  const std::string project = *prusa_project_config(plate);
  EXPECT_NE(project.find("; extrusion_multiplier = 1.15\n"), std::string::npos);
  EXPECT_NE(project.find("; nozzle_diameter = 0.4\n"), std::string::npos);
  EXPECT_EQ(prusa_object_extruder(plate, 1), 1);
}

// Per part (by where it stands on the plate): model volume deposited, mm³.
struct PartVolumes {
  double upper = 0, base = 0;
};

PartVolumes part_volumes(const fs::path& gcode, const Plate& plate, bool cura) {
  const mesh::BoundingBox bu = mesh::bounding_box(plate.objects[0].mesh),
                          bl = mesh::bounding_box(plate.objects[1].mesh);
  gcode::ReadOptions o;
  if (cura) o.filament_diameter_mm = 1.75;
  o.region_of = gcode::box_classifier({{bu.min - Vec3(1, 1, 1), bu.max + Vec3(1, 1, 1), 0},
                                       {bl.min - Vec3(1, 1, 1), bl.max + Vec3(1, 1, 1), 1}});
  auto r = gcode::measure_gcode(gcode, o);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().describe());
  if (!r.ok() || r->by_region.size() < 2) return {};
  return {gcode::model_sum(r->by_region[0]).volume.zeroth,
          gcode::model_sum(r->by_region[1]).volume.zeroth};
}

// Each slicer once with PLA for both parts and once with a copperFill base.
class PartMaterialsSlicers : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    if (have_program("prusa-slicer")) {
      prusa_one_ = slice_plate(SlicerKind::kPrusaSlicer, plate_with(pla(), pla()), *dir_, "p1");
      prusa_two_ = slice_plate(SlicerKind::kPrusaSlicer, plate_with(pla(), copper()), *dir_, "p2");
    }
    if (have_program("CuraEngine")) {
      cura_one_ = slice_plate(SlicerKind::kCuraEngine, plate_with(pla(), pla()), *dir_, "c1");
      cura_two_ = slice_plate(SlicerKind::kCuraEngine, plate_with(pla(), copper()), *dir_, "c2");
    }
  }
  static void TearDownTestSuite() { delete dir_; }
  static test::TempDir* dir_;
  static std::optional<fs::path> prusa_one_, prusa_two_, cura_one_, cura_two_;
};
test::TempDir* PartMaterialsSlicers::dir_ = nullptr;
std::optional<fs::path> PartMaterialsSlicers::prusa_one_, PartMaterialsSlicers::prusa_two_,
    PartMaterialsSlicers::cura_one_, PartMaterialsSlicers::cura_two_;

// What PrusaSlicer 2.5 really reads from the project: the G-code selects T1 for L with its
// own temperatures, lays L at 115 % and U as before, and its own footer weighs each extruder's
// filament at that extruder's density — the same grams as our E integration at each part's
// density (a second computation, PrusaSlicer's).
TEST_F(PartMaterialsSlicers, PrusaSlicerPrintsEachPartWithItsExtruderAndFilament) {
  if (!prusa_one_ || !prusa_two_) GTEST_SKIP() << "prusa-slicer is not installed";
  const std::string text = read_text(*prusa_two_);
  EXPECT_NE(text.find("\nM104 S225 T1"), std::string::npos);  // L's first layer, extruder 2
  EXPECT_NE(text.find("\nM104 S215 T0"), std::string::npos);
  EXPECT_NE(text.find("\nT1\n"), std::string::npos);
  EXPECT_NE(text.find("; filament_density = 1.24,3.9"), std::string::npos);
  EXPECT_NE(text.find("; extrusion_multiplier = 1,1.15"), std::string::npos);
  // Every extrusion inside L's label is made with T1, U's with T0.
  std::string tool, object;
  std::map<std::string, std::set<std::string>> tools_of;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("; printing object ", 0) == 0) object = line.substr(18, line.find(' ', 18) - 18);
    if (line.rfind("; stop printing object", 0) == 0) object.clear();
    if (line.size() >= 2 && line[0] == 'T' && std::isdigit(line[1])) tool = line;
    if (!object.empty() && line.rfind("G1 ", 0) == 0 && line.find(" E") != std::string::npos &&
        (line.find(" X") != std::string::npos || line.find(" Y") != std::string::npos))
      tools_of[object].insert(tool);
  }
  EXPECT_EQ(tools_of["upper"], std::set<std::string>{"T0"});
  EXPECT_EQ(tools_of["base"], std::set<std::string>{"T1"});

  const Plate two = plate_with(pla(), copper());
  const PartVolumes one_v = part_volumes(*prusa_one_, two, false),
                    two_v = part_volumes(*prusa_two_, two, false);
  ASSERT_GT(one_v.base, 0);
  EXPECT_NEAR(two_v.base / one_v.base, 1.15, 0.005);
  EXPECT_NEAR(two_v.upper / one_v.upper, 1.0, 0.005);
  // PrusaSlicer's footer: "; filament used [g] = U, L" (its skirt is extruder 1's).
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(text, m, std::regex(R"(; filament used \[g\] = ([\d.]+), ([\d.]+))")));
  const double base_g = std::stod(m[2].str());
  EXPECT_NEAR(two_v.base * 3.9e-3, base_g, 0.01 * base_g + 0.01);
}

// CuraEngine: one extruder, so one temperature, but L at its flow: 115 % of the PLA slice.
TEST_F(PartMaterialsSlicers, CuraEngineLaysEachPartAtItsFlow) {
  if (!cura_one_ || !cura_two_) GTEST_SKIP() << "CuraEngine is not installed";
  const Plate two = plate_with(pla(), copper());
  const PartVolumes one_v = part_volumes(*cura_one_, two, true),
                    two_v = part_volumes(*cura_two_, two, true);
  ASSERT_GT(one_v.base, 0);
  EXPECT_NEAR(two_v.base / one_v.base, 1.15, 0.01);
  EXPECT_NEAR(two_v.upper / one_v.upper, 1.0, 0.005);
}

}  // namespace
}  // namespace rolypoly::slicer
