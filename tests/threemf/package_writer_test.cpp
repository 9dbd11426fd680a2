// The 3MF package writer (threemf/package_writer.h), read back by our 3MF reader and the zip
// reader: objects of several volumes, metadata, build items and extra entries.
#include <gtest/gtest.h>

#include <pugixml.hpp>
#include <string>

#include "support/solids.h"
#include "threemf/package_writer.h"
#include "threemf/threemf_reader.h"
#include "threemf/zip_archive.h"

namespace rolypoly::threemf {
namespace {

std::string entry(const std::string& zip_bytes, const std::string& name) {
  auto reader = ZipReader::open(zip_bytes, "test.3mf");
  if (!reader) return {};
  auto index = reader->find(name);
  if (!index) return {};
  auto data = reader->read(*index);
  return data ? *data : std::string();
}

TEST(PackageWriter, AnObjectsVolumesShareOneVertexListAndReadBackAsOneMesh) {
  const mesh::TriangleMesh a = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 2, 3));
  const mesh::TriangleMesh b = test::box_mesh(Vec3(5, 0, 0), Vec3(6, 1, 1.5));
  Model model;
  model.objects.push_back({"two & more", {{"a", &a}, {"b", &b}}, {}});
  const Result<std::string> xml = model_part_xml(model);
  ASSERT_TRUE(xml.ok()) << xml.error().describe();
  const Result<std::vector<BuildObject>> read = read_3mf_model_xml(*xml, "two.3mf");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  ASSERT_EQ(read->size(), 1u);
  const mesh::TriangleMesh& m = (*read)[0].mesh;
  EXPECT_EQ((*read)[0].name, "two & more");
  ASSERT_EQ(m.vertices.size(), a.vertices.size() + b.vertices.size());
  ASSERT_EQ(m.triangles.size(), a.triangles.size() + b.triangles.size());
  // b's triangles point at b's vertices, after a's.
  const std::size_t first_b = a.triangles.size();
  for (std::size_t t = 0; t < b.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(m.vertices[m.triangles[first_b + t][k]], b.vertices[b.triangles[t][k]]);
}

TEST(PackageWriter, MetadataNamespacesAndItemsAreWrittenAsAsked) {
  const mesh::TriangleMesh a = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  Model model;
  model.namespaces = {{"cura", "http://software.ultimaker.com/xml/cura/3mf/2015/10"}};
  model.metadata = {{"rolypoly:note", "a < b"}};
  model.comment = "read me";
  model.objects.push_back({"cube", {{"cube", &a}}, {{"cura:infill_sparse_density", "15"}}});
  model.item_identity_transform = true;
  model.item_printable = true;
  const Result<std::string> xml = model_part_xml(model);
  ASSERT_TRUE(xml.ok()) << xml.error().describe();
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(xml->c_str(), pugi::parse_default | pugi::parse_comments));
  const pugi::xml_node root = doc.child("model");
  EXPECT_STREQ(root.attribute("unit").value(), "millimeter");
  EXPECT_STREQ(root.attribute("xmlns:cura").value(),
               "http://software.ultimaker.com/xml/cura/3mf/2015/10");
  EXPECT_STREQ(root.find_child_by_attribute("metadata", "name", "rolypoly:note").text().get(),
               "a < b");
  EXPECT_EQ(
      std::string(root.find_child_by_attribute("metadata", "name", "Application").text().get())
          .rfind("rolypoly ", 0),
      0u);
  bool comment = false;
  for (pugi::xml_node n : root.children())
    comment = comment || (n.type() == pugi::node_comment && std::string(n.value()) == " read me ");
  EXPECT_TRUE(comment);
  const pugi::xml_node group = root.child("resources").child("object").child("metadatagroup");
  EXPECT_STREQ(
      group.find_child_by_attribute("metadata", "name", "cura:infill_sparse_density").text().get(),
      "15");
  const pugi::xml_node item = root.child("build").child("item");
  EXPECT_STREQ(item.attribute("transform").value(), "1 0 0 0 1 0 0 0 1 0 0 0");
  EXPECT_STREQ(item.attribute("printable").value(), "1");
}

TEST(PackageWriter, ExtraEntriesFollowTheModelWithAContentType) {
  const mesh::TriangleMesh a = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  Model model;
  model.objects.push_back({"cube", {{"cube", &a}}, {}});
  const Result<std::string> plain = package_bytes(*model_part_xml(model));
  const Result<std::string> with =
      package_bytes(*model_part_xml(model), {{"Metadata/Slic3r_PE_model.config", "<config/>\n"}});
  ASSERT_TRUE(plain.ok() && with.ok());
  EXPECT_EQ(entry(plain.value(), "[Content_Types].xml").find("Extension=\"config\""),
            std::string::npos);
  EXPECT_NE(entry(*with, "[Content_Types].xml").find("Extension=\"config\""), std::string::npos);
  EXPECT_EQ(entry(*with, "Metadata/Slic3r_PE_model.config"), "<config/>\n");
  const Result<std::vector<BuildObject>> read = read_3mf_objects(*with, "cube.3mf");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_EQ((*read)[0].mesh.vertices, a.vertices);
}

TEST(PackageWriter, ADefectNamesTheVolumeAndTheObject) {
  mesh::TriangleMesh a = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  mesh::TriangleMesh b = a;
  b.triangles[2][1] = 99;
  Model model;
  model.objects.push_back({"upper", {{"upper", &a}, {"infill 15 %", &b}}, {}});
  const Result<std::string> xml = model_part_xml(model);
  ASSERT_FALSE(xml.ok());
  EXPECT_EQ(xml.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(xml.error().message,
            "triangle 2 of infill 15 % in object 1 (upper) refers to a vertex out of range");
  EXPECT_FALSE(model_part_xml(Model{}).ok());
}

}  // namespace
}  // namespace rolypoly::threemf
