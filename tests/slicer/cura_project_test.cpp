// The Cura flavour: per-object cura: settings, infill meshes as their own objects that
// reach down to the bed so that Cura's drop-to-plate leaves them where they were put.
#include "slicer/cura_project.h"

#include <gtest/gtest.h>

#include <map>

#include "slicer/plate_fixture.h"
#include "slicer/slicer_test_support.h"
#include "threemf/threemf_reader.h"

namespace rolypoly::slicer {
namespace {

using namespace test_support;

struct CuraObjectView {
  std::string name;
  std::map<std::string, std::string> settings;
  double min_z = 1e300, max_z = -1e300;
};

std::vector<CuraObjectView> cura_objects(const std::string& bytes) {
  pugi::xml_document doc;
  EXPECT_TRUE(doc.load_string(zip_entry(bytes, "3D/3dmodel.model").c_str()));
  std::vector<CuraObjectView> out;
  const pugi::xml_node model = doc.child("model");
  EXPECT_STREQ(model.attribute("xmlns:cura").value(),
               "http://software.ultimaker.com/xml/cura/3mf/2015/10");
  for (pugi::xml_node o : model.child("resources").children("object")) {
    CuraObjectView v;
    v.name = o.attribute("name").value();
    for (pugi::xml_node m : o.child("metadatagroup").children("metadata")) {
      std::string key = m.attribute("name").value();
      EXPECT_EQ(key.rfind("cura:", 0), 0u) << key;
      v.settings[key.substr(5)] = m.text().get();
    }
    for (pugi::xml_node p : o.child("mesh").child("vertices").children("vertex")) {
      v.min_z = std::min(v.min_z, p.attribute("z").as_double());
      v.max_z = std::max(v.max_z, p.attribute("z").as_double());
    }
    out.push_back(std::move(v));
  }
  std::size_t items = 0;
  for (pugi::xml_node i : model.child("build").children("item")) (void)i, ++items;
  EXPECT_EQ(items, out.size());
  return out;
}

TEST(CuraProject, PartsAndInfillMeshesAreObjectsWithCuraSettings) {
  const std::vector<CuraObjectView> objects =
      cura_objects(*cura_project_bytes(test_fixture::cube_plate()));
  ASSERT_EQ(objects.size(), 3u);
  EXPECT_EQ(objects[0].name, "upper");
  EXPECT_EQ(objects[0].settings.at("infill_sparse_density"), "15");
  EXPECT_EQ(objects[0].settings.at("infill_pattern"), "gyroid");
  EXPECT_EQ(objects[0].settings.at("wall_line_count"), "2");
  EXPECT_EQ(objects[0].settings.at("top_layers"), "5");
  EXPECT_EQ(objects[0].settings.at("bottom_layers"), "4");
  EXPECT_EQ(objects[0].settings.count("infill_mesh"), 0u);
  EXPECT_EQ(objects[1].name, "base");
  EXPECT_EQ(objects[1].settings.at("infill_sparse_density"), "100");
  EXPECT_EQ(objects[2].settings.at("infill_mesh"), "True");
  EXPECT_EQ(objects[2].settings.at("infill_sparse_density"), "80");
  // No derived value is pinned for the Cura application: it evaluates its formulas.
  EXPECT_EQ(objects[2].settings.count("infill_line_distance"), 0u);
}

TEST(CuraProject, EveryObjectReachesDownToTheBed) {
  // The modifier of the upper half floats 12 mm up: its anchor keeps it there.
  Plate plate = test_fixture::cube_plate();
  plate.objects[0].modifiers[0].mesh = transformed(
      test::box_mesh(Vec3(-13, -13, test_fixture::kH + 12), Vec3(13, 13, test_fixture::kH + 25)),
      plate.objects[0].toy_to_plate);
  for (const CuraObjectView& o : cura_objects(*cura_project_bytes(plate)))
    EXPECT_LE(o.min_z, 0.0) << o.name;
}

TEST(CuraProject, AnchorStandsOutsideThePartOnTheBed) {
  const mesh::TriangleMesh part = test::box_mesh(Vec3(0, 0, 0), Vec3(10, 10, 10));
  const mesh::TriangleMesh modifier = test::box_mesh(Vec3(2, 2, 5), Vec3(8, 8, 9));
  const mesh::TriangleMesh anchored = anchored_to_bed(modifier, mesh::bounding_box(part));
  ASSERT_EQ(anchored.triangles.size(), 16u);
  for (std::size_t v = 8; v < anchored.vertices.size(); ++v) {
    EXPECT_GE(anchored.vertices[v].z(), 0.0);
    EXPECT_LT(anchored.vertices[v].y(), 0.0);  // in front of the part
  }
  EXPECT_DOUBLE_EQ(mesh::bounding_box(anchored).min.z(), 0.0);
  // Closed and outward: the signed volume is the box's plus the tetrahedron's.
  double volume = 0;
  for (const mesh::Triangle& t : anchored.triangles)
    volume +=
        anchored.vertices[t[0]].dot(anchored.vertices[t[1]].cross(anchored.vertices[t[2]])) / 6.0;
  EXPECT_NEAR(volume, 6 * 6 * 4 + 0.125 / 6, 1e-9);
}

// Read back as a model, the project is its two parts; its infill mesh is named as left out.
TEST(CuraProject, OurReaderReadsItBack) {
  const std::string bytes = *cura_project_bytes(test_fixture::cube_plate());
  auto read = threemf::read_3mf_parts(bytes, "toy.cura.3mf");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_EQ(read->objects.size(), 2u);
  EXPECT_EQ(read->skipped.count, 1u);
  ASSERT_EQ(read->skipped.kinds.size(), 1u);
  EXPECT_EQ(read->skipped.kinds[0].first, "cura:infill_mesh");
}

TEST(CuraProject, PatternCuraLacksIsUnsupported) {
  auto r = cura_project_bytes(test_fixture::cube_plate(test_fixture::print_profile("honeycomb")));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kUnsupported);
}

// A part without triangles, or without the vertices its triangles name, is the caller's
// error, reported as one, not a crash (the upper part's box places its infill meshes' anchors).
TEST(CuraProject, APlateObjectWithAnEmptyMeshIsAnError) {
  for (const std::size_t part : {0u, 1u})
    for (const bool keep_triangles : {false, true}) {
      SCOPED_TRACE(testing::Message() << "part " << part << ", triangles kept " << keep_triangles);
      Plate plate = test_fixture::cube_plate();
      plate.objects[part].mesh.vertices = {};
      if (!keep_triangles) plate.objects[part].mesh.triangles.clear();
      const Result<std::string> r = cura_project_bytes(plate);
      ASSERT_FALSE(r.ok());
      EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
      EXPECT_NE(r.error().message.find(plate.objects[part].name), std::string::npos)
          << r.error().message;
    }
}

}  // namespace
}  // namespace rolypoly::slicer
