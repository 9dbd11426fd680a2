#include <gtest/gtest.h>

#include <cmath>

#include "mesh/io_test_helpers.h"
#include "mesh/mesh_reader.h"
#include "support/solids.h"
#include "threemf/threemf_reader.h"
#include "threemf/threemf_writer.h"
#include "threemf/zip_archive.h"

namespace rolypoly::threemf {
namespace {

constexpr const char* kRels =
    R"(<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
 <Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
</Relationships>
)";

constexpr const char* kTetraMesh = R"(<mesh><vertices>
<vertex x="0" y="0" z="0"/><vertex x="3" y="0" z="0"/><vertex x="0" y="5" z="0"/><vertex x="0" y="0" z="7"/>
</vertices><triangles>
<triangle v1="0" v2="2" v3="1"/><triangle v1="0" v2="1" v3="3"/><triangle v1="0" v2="3" v3="2"/><triangle v1="1" v2="2" v3="3"/>
</triangles></mesh>)";

// A model part around `resources` and `build` (both without their tags).
std::string model(std::string_view resources, std::string_view build,
                  std::string_view attributes = R"(unit="millimeter")") {
  return std::string(R"(<?xml version="1.0" encoding="UTF-8"?>
<model )") +
         std::string(attributes) +
         R"( xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">
<resources>
)" + std::string(resources) +
         "\n</resources>\n<build>\n" + std::string(build) + "\n</build>\n</model>\n";
}

std::string package(std::vector<ZipEntry> entries, bool with_rels = true) {
  if (with_rels) entries.insert(entries.begin(), ZipEntry{"_rels/.rels", kRels});
  Result<std::string> bytes = build_zip(entries);
  EXPECT_TRUE(bytes.ok());
  return bytes.ok() ? *bytes : std::string();
}

std::string tetra_package(std::string_view item = R"(<item objectid="1"/>)",
                          std::string_view attributes = R"(unit="millimeter")") {
  return package({{"3D/3dmodel.model",
                   model(std::string(R"(<object id="1" type="model">)") + kTetraMesh + "</object>",
                         item, attributes)}});
}

Result<mesh::TriangleMesh> read(std::string_view bytes, const mesh::ReadLimits& limits = {}) {
  return read_3mf_from_memory(bytes, "toy.3mf", limits);
}

mesh::TriangleMesh transformed(mesh::TriangleMesh m, const Mat3& linear, const Vec3& shift) {
  for (Vec3& v : m.vertices) v = linear * v + shift;
  return m;
}

TEST(ThreeMf, WrittenObjectsReadBackExactlyWithTheirNames) {
  test::io::TempDir dir;
  mesh::TriangleMesh tet = test::io::tetrahedron();
  tet.vertices[1] = Vec3(0.1, 1.0 / 3.0, -2e-9);
  const std::vector<BuildObject> objects = {
      {"box & <friends>", test::box_mesh(Vec3(-1, 2, 3), Vec3(4, 5.5, 6))}, {"tetra", tet}};
  ASSERT_TRUE(write_3mf(objects, dir / "plate.3mf").ok());
  const std::string bytes = test::io::read_bytes(dir / "plate.3mf");
  const Result<std::vector<BuildObject>> read = read_3mf_objects(bytes, "plate.3mf");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  ASSERT_EQ(read->size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ((*read)[i].name, objects[i].name);
    EXPECT_EQ((*read)[i].mesh.vertices, objects[i].mesh.vertices);
    EXPECT_EQ((*read)[i].mesh.triangles, objects[i].mesh.triangles);
  }
  const Result<mesh::TriangleMesh> merged = read_3mf(dir / "plate.3mf");
  ASSERT_TRUE(merged.ok()) << merged.error().describe();
  EXPECT_EQ(merged->triangles.size(), 16u);
  EXPECT_EQ(merged->triangles[12], (mesh::Triangle{8, 10, 9}));
}

TEST(ThreeMf, WriterOutputIsTheSameBytesEachTime) {
  const std::vector<BuildObject> objects = {{"tet", test::io::tetrahedron()}};
  EXPECT_EQ(*threemf_bytes(objects), *threemf_bytes(objects));
}

TEST(ThreeMf, WriterRefusesAnEmptyPlateAndKeepsNoFile) {
  test::io::TempDir dir;
  const Status status = write_3mf({}, dir / "plate.3mf");
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, ErrorCode::kInvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir / "plate.3mf"));
}

TEST(ThreeMf, ReadMeshDispatchesOnTheExtension) {
  test::io::TempDir dir;
  test::io::write_bytes(dir / "toy.3MF", tetra_package());
  const Result<mesh::TriangleMesh> m = mesh::read_mesh(dir / "toy.3MF");
  ASSERT_TRUE(m.ok()) << m.error().describe();
  EXPECT_TRUE(test::io::same_soup(*m, test::io::tetrahedron()));
}

struct UnitCase {
  const char* unit;
  double mm;
};

class ThreeMfUnits : public ::testing::TestWithParam<UnitCase> {};

TEST_P(ThreeMfUnits, CoordinatesAreConvertedToMillimetres) {
  const std::string attributes = std::string("unit=\"") + GetParam().unit + "\"";
  const Result<mesh::TriangleMesh> m = read(
      tetra_package(R"(<item objectid="1" transform="1 0 0 0 1 0 0 0 1 1 2 3"/>)", attributes));
  ASSERT_TRUE(m.ok()) << m.error().describe();
  const double s = GetParam().mm;
  EXPECT_TRUE(test::io::same_soup(
      *m, transformed(test::io::tetrahedron(), Mat3::Identity() * s, Vec3(1, 2, 3) * s), 1e-9 * s));
}

INSTANTIATE_TEST_SUITE_P(ThreeMf, ThreeMfUnits,
                         ::testing::Values(UnitCase{"micron", 0.001}, UnitCase{"millimeter", 1},
                                           UnitCase{"centimeter", 10}, UnitCase{"inch", 25.4},
                                           UnitCase{"foot", 304.8}, UnitCase{"meter", 1000}));

TEST(ThreeMf, MissingUnitMeansMillimetres) {
  const Result<mesh::TriangleMesh> m = read(tetra_package(R"(<item objectid="1"/>)", ""));
  ASSERT_TRUE(m.ok()) << m.error().describe();
  EXPECT_TRUE(test::io::same_soup(*m, test::io::tetrahedron()));
}

TEST(ThreeMf, UnknownUnitIsUnsupportedAtTheModelLine) {
  const Result<mesh::TriangleMesh> m =
      read(tetra_package(R"(<item objectid="1"/>)", R"(unit="furlong")"));
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kUnsupported);
  EXPECT_EQ(m.error().where, "toy.3mf: 3D/3dmodel.model: line 2");
}

TEST(ThreeMf, BuildItemTransformIsApplied) {
  // Row-vector 3MF matrix: a quarter turn about z (x -> y), then a shift.
  const Result<mesh::TriangleMesh> m =
      read(tetra_package(R"(<item objectid="1" transform="0 1 0 -1 0 0 0 0 2 10 20 30"/>)"));
  ASSERT_TRUE(m.ok()) << m.error().describe();
  Mat3 linear;
  linear << 0, -1, 0, 1, 0, 0, 0, 0, 2;
  EXPECT_TRUE(test::io::same_soup(
      *m, transformed(test::io::tetrahedron(), linear, Vec3(10, 20, 30)), 1e-12));
}

TEST(ThreeMf, MirroringTransformReversesTheTriangles) {
  const Result<mesh::TriangleMesh> m =
      read(tetra_package(R"(<item objectid="1" transform="-1 0 0 0 1 0 0 0 1 0 0 0"/>)"));
  ASSERT_TRUE(m.ok()) << m.error().describe();
  EXPECT_EQ(m->triangles[0], (mesh::Triangle{0, 1, 2}));  // was {0, 2, 1}
  EXPECT_EQ(m->vertices[1], Vec3(-3, 0, 0));
}

TEST(ThreeMf, ComponentsAreResolvedWithTheirTransforms) {
  const std::string resources =
      std::string(R"(<object id="1" type="model">)") + kTetraMesh + R"(</object>
<object id="2" type="model"><components>
 <component objectid="1" transform="1 0 0 0 1 0 0 0 1 100 0 0"/>
 <component objectid="1"/>
</components></object>
<object id="3" name="pair of pairs" type="model"><components>
 <component objectid="2" transform="1 0 0 0 1 0 0 0 1 0 0 50"/>
</components></object>)";
  const std::string bytes = package({{"3D/3dmodel.model", model(resources, R"(<item objectid="3"
                                        transform="1 0 0 0 1 0 0 0 1 0 7 0"/>)")}});
  const Result<std::vector<BuildObject>> objects = read_3mf_objects(bytes, "toy.3mf");
  ASSERT_TRUE(objects.ok()) << objects.error().describe();
  ASSERT_EQ(objects->size(), 1u);
  EXPECT_EQ(objects->front().name, "pair of pairs");
  const mesh::TriangleMesh& m = objects->front().mesh;
  ASSERT_EQ(m.triangles.size(), 8u);
  EXPECT_EQ(m.vertices[1], Vec3(103, 7, 50));
  EXPECT_EQ(m.vertices[5], Vec3(3, 7, 50));
}

TEST(ThreeMf, ProductionPathComponentsReadOtherModelParts) {
  const std::string root = model(
      R"(<object id="1" type="model"><components>
 <component p:path="/3D/Objects/part.model" objectid="7" transform="1 0 0 0 1 0 0 0 1 0 0 1"/>
</components></object>)",
      R"(<item objectid="1"/>)",
      R"(unit="millimeter" xmlns:p="http://schemas.microsoft.com/3dmanufacturing/production/2015/06" requiredextensions="p")");
  const std::string part =
      model(std::string(R"(<object id="7" type="model">)") + kTetraMesh + "</object>", "");
  const Result<mesh::TriangleMesh> m =
      read(package({{"3D/3dmodel.model", root}, {"3D/Objects/part.model", part}}));
  ASSERT_TRUE(m.ok()) << m.error().describe();
  EXPECT_TRUE(test::io::same_soup(
      *m, transformed(test::io::tetrahedron(), Mat3::Identity(), Vec3(0, 0, 1))));
}

TEST(ThreeMf, ModelPartIsFoundThroughTheRelationships) {
  const std::string rels =
      R"(<?xml version="1.0"?><Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
<Relationship Target="/3D/thumbnail.png" Id="r1" Type="http://schemas.openxmlformats.org/package/2006/relationships/metadata/thumbnail"/>
<Relationship Target="/3D/Main.model" Id="r0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
</Relationships>)";
  const std::string main =
      model(std::string(R"(<object id="1" type="model">)") + kTetraMesh + "</object>",
            R"(<item objectid="1" transform="1 0 0 0 1 0 0 0 1 5 0 0"/>)");
  const std::string decoy =
      model(std::string(R"(<object id="1" type="model">)") + kTetraMesh + "</object>",
            R"(<item objectid="1"/>)");
  const Result<mesh::TriangleMesh> m = read(package(
      {{"_rels/.rels", rels}, {"3D/3dmodel.model", decoy}, {"3D/Main.model", main}}, false));
  ASSERT_TRUE(m.ok()) << m.error().describe();
  EXPECT_EQ(m->vertices[0], Vec3(5, 0, 0));
}

TEST(ThreeMf, PackageWithoutRelationshipsFallsBackToTheUsualModelPath) {
  const Result<mesh::TriangleMesh> m =
      read(package({{"3D/3dmodel.model", model(std::string(R"(<object id="1" type="model">)") +
                                                   kTetraMesh + "</object>",
                                               R"(<item objectid="1"/>)")}},
                   false));
  ASSERT_TRUE(m.ok()) << m.error().describe();
  EXPECT_EQ(m->triangles.size(), 4u);
}

TEST(ThreeMf, ComponentCycleIsAnError) {
  const std::string resources = R"(<object id="1" type="model"><components>
 <component objectid="2"/></components></object>
<object id="2" type="model"><components>
 <component objectid="1"/></components></object>)";
  const Result<mesh::TriangleMesh> m =
      read(package({{"3D/3dmodel.model", model(resources, R"(<item objectid="1"/>)")}}));
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kParse);
  EXPECT_EQ(m.error().where, "toy.3mf: 3D/3dmodel.model: line 7");
}

TEST(ThreeMf, DeepComponentNestingIsALimitError) {
  std::string resources =
      std::string(R"(<object id="1" type="model">)") + kTetraMesh + "</object>\n";
  for (int id = 2; id <= 40; ++id) {
    resources += "<object id=\"" + std::to_string(id) + "\"><components><component objectid=\"" +
                 std::to_string(id - 1) + "\"/></components></object>\n";
  }
  const Result<mesh::TriangleMesh> m =
      read(package({{"3D/3dmodel.model", model(resources, R"(<item objectid="40"/>)")}}));
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kLimit);
}

TEST(ThreeMf, InstancingBeyondTheTriangleLimitIsALimitError) {
  // Ten levels of ten instances: 10^10 tetrahedra if expanded.
  std::string resources =
      std::string(R"(<object id="1" type="model">)") + kTetraMesh + "</object>\n";
  for (int id = 2; id <= 11; ++id) {
    resources += "<object id=\"" + std::to_string(id) + "\"><components>";
    for (int k = 0; k < 10; ++k) {
      resources += "<component objectid=\"" + std::to_string(id - 1) + "\"/>";
    }
    resources += "</components></object>\n";
  }
  mesh::ReadLimits limits;
  limits.max_triangles = 10'000;
  const Result<mesh::TriangleMesh> m =
      read(package({{"3D/3dmodel.model", model(resources, R"(<item objectid="11"/>)")}}), limits);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kLimit);
  EXPECT_EQ(m.error().where.rfind("toy.3mf: 3D/3dmodel.model: line ", 0), 0u);
}

TEST(ThreeMf, TriangleIndexOutOfRangeNamesTheObjectAndLine) {
  const std::string resources = R"(<object id="4" type="model"><mesh><vertices>
<vertex x="0" y="0" z="0"/><vertex x="1" y="0" z="0"/><vertex x="0" y="1" z="0"/>
</vertices><triangles>
<triangle v1="0" v2="1" v3="2"/>
<triangle v1="0" v2="3" v3="2"/>
</triangles></mesh></object>)";
  const Result<mesh::TriangleMesh> m =
      read(package({{"3D/3dmodel.model", model(resources, R"(<item objectid="4"/>)")}}));
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kParse);
  EXPECT_EQ(m.error().where, "toy.3mf: 3D/3dmodel.model: line 8");
  EXPECT_NE(m.error().message.find("triangle 1 of object 4"), std::string::npos)
      << m.error().message;
}

TEST(ThreeMf, NanVertexIsAnErrorAtItsLine) {
  const std::string resources = R"(<object id="1" type="model"><mesh><vertices>
<vertex x="0" y="0" z="0"/>
<vertex x="NaN" y="0" z="0"/>
</vertices><triangles/></mesh></object>)";
  const Result<mesh::TriangleMesh> m =
      read(package({{"3D/3dmodel.model", model(resources, R"(<item objectid="1"/>)")}}));
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kParse);
  EXPECT_EQ(m.error().where, "toy.3mf: 3D/3dmodel.model: line 6");
}

TEST(ThreeMf, ItemReferringToAMissingObjectIsAnError) {
  const Result<mesh::TriangleMesh> m = read(tetra_package(R"(<item objectid="9"/>)"));
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kParse);
  EXPECT_NE(m.error().message.find("object 9"), std::string::npos);
}

TEST(ThreeMf, EmptyBuildIsAnInvalidMesh) {
  const Result<mesh::TriangleMesh> m = read(tetra_package(""));
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kInvalidMesh);
}

TEST(ThreeMf, MalformedXmlNamesTheLine) {
  const Result<mesh::TriangleMesh> m =
      read(package({{"3D/3dmodel.model",
                     "<?xml version=\"1.0\"?>\n<model>\n<resources>\n<object id=\"1\">\n"
                     "<mesh></vertices>\n</model>\n"}}));
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kParse);
  EXPECT_EQ(m.error().where, "toy.3mf: 3D/3dmodel.model: line 5");
}

TEST(ThreeMf, RequiredUnknownExtensionIsUnsupported) {
  const Result<mesh::TriangleMesh> m = read(tetra_package(
      R"(<item objectid="1"/>)",
      R"(unit="millimeter" xmlns:b="http://schemas.microsoft.com/3dmanufacturing/beamlattice/2017/02" requiredextensions="b")"));
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kUnsupported);
  EXPECT_NE(m.error().message.find("beamlattice"), std::string::npos);
}

TEST(ThreeMf, EntryNameWithDotDotIsRefused) {
  const std::string bytes = package({{"3D/3dmodel.model", model("", "")}, {"../../evil.txt", "x"}});
  const Result<mesh::TriangleMesh> m = read(bytes);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kParse);
  EXPECT_EQ(m.error().where, "toy.3mf");
  EXPECT_NE(m.error().message.find("../../evil.txt"), std::string::npos);
}

TEST(ThreeMf, AbsoluteEntryNameIsRefused) {
  const Result<mesh::TriangleMesh> m =
      read(package({{"3D/3dmodel.model", model("", "")}, {"/etc/evil", "x"}}));
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kParse);
}

TEST(ThreeMf, CompressionBombIsRefused) {
  const std::string zeros(20u << 20, '0');  // 20 MiB that deflate to about 20 KiB
  const Result<mesh::TriangleMesh> m = read(*build_zip({{"3D/3dmodel.model", zeros}}, 9));
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kLimit);
  EXPECT_EQ(m.error().where, "toy.3mf: 3D/3dmodel.model");
}

TEST(ThreeMf, NotAZipArchiveIsAParseError) {
  const Result<mesh::TriangleMesh> m = read("PK\x03\x04 but not really a zip archive");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kParse);
  EXPECT_EQ(m.error().where, "toy.3mf");
}

TEST(ThreeMf, ArchiveWithoutAModelPartIsAParseError) {
  const Result<mesh::TriangleMesh> m = read(package({{"readme.txt", "hello"}}, false));
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kParse);
}

double signed_volume(const mesh::TriangleMesh& m) {
  double six_v = 0;
  for (const mesh::Triangle& t : m.triangles) {
    six_v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]]));
  }
  return six_v / 6;
}

TEST(ThreeMf, PrusaSlicerExportIsPlacedByItsBuildTransform) {
  const std::filesystem::path data = ROLYPOLY_TEST_DATA_DIR;
  const Result<mesh::TriangleMesh> m = read_3mf(data / "mesh" / "prusaslicer_box.3mf");
  ASSERT_TRUE(m.ok()) << m.error().describe();
  EXPECT_EQ(m->triangles.size(), 12u);
  const mesh::BoundingBox box = mesh::bounding_box(*m);
  EXPECT_EQ(box.min, Vec3(90, 60, 0));
  EXPECT_EQ(box.max, Vec3(110, 100, 10));
  EXPECT_NEAR(signed_volume(*m), 8000, 1e-9);
  // PrusaSlicer's own OBJ export of the same placed box is the same surface.
  const Result<mesh::TriangleMesh> obj = mesh::read_mesh(data / "mesh" / "prusaslicer_box.obj");
  ASSERT_TRUE(obj.ok()) << obj.error().describe();
  EXPECT_TRUE(test::io::same_soup(*m, *obj, 1e-9));
}

TEST(ThreeMfZip, EntryAboveTheSizeLimitIsRefused) {
  const std::string bytes = *build_zip({{"big.bin", std::string(5000, 'x')}});
  ZipLimits limits;
  limits.max_entry_bytes = 4096;
  Result<ZipReader> zip = ZipReader::open(bytes, "a.zip", limits);
  ASSERT_TRUE(zip.ok()) << zip.error().describe();
  const Result<std::string> data = zip->read(0);
  ASSERT_FALSE(data.ok());
  EXPECT_EQ(data.error().code, ErrorCode::kLimit);
  EXPECT_EQ(data.error().where, "a.zip: big.bin");
}

TEST(ThreeMfZip, EntryLongerThanItsDeclaredSizeIsAnError) {
  std::string bytes = *build_zip({{"data.txt", std::string(3000, 'y')}});
  // Lower the declared size in the local header (offset 22) and the central directory
  // entry (offset 24) alike, as a crafted archive would.
  auto patch = [&bytes](std::size_t at) {
    const std::uint32_t smaller = 100;
    for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<char>(smaller >> (8 * i));
  };
  patch(bytes.find("PK\x03\x04") + 22);
  patch(bytes.find("PK\x01\x02") + 24);
  Result<ZipReader> zip = ZipReader::open(bytes, "a.zip");
  if (!zip.ok()) {
    EXPECT_EQ(zip.error().code, ErrorCode::kParse);  // libzip saw it first
    return;
  }
  const Result<std::string> data = zip->read(0);
  ASSERT_FALSE(data.ok());
  EXPECT_EQ(data.error().where, "a.zip: data.txt");
}

}  // namespace
}  // namespace rolypoly::threemf
