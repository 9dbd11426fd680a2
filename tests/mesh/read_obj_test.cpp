#include <gtest/gtest.h>

#include "mesh/io_test_helpers.h"
#include "mesh/mesh_reader.h"
#include "support/solids.h"

namespace rolypoly::mesh {
namespace {

Result<TriangleMesh> read_obj(std::string_view text, const ReadLimits& limits = {}) {
  return read_mesh_from_memory(text, "obj", "toy.obj", limits);
}

TEST(ReadObj, BoxRoundTripsWithSharedVertices) {
  const TriangleMesh box = test::box_mesh(Vec3(-1.5, 0, 2), Vec3(3, 4.125, 9));
  const Result<TriangleMesh> read = read_obj(test::io::obj_text(box));
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_EQ(read->vertices, box.vertices);
  EXPECT_EQ(read->triangles, box.triangles);
}

TEST(ReadObj, PolygonsAreFanTriangulated) {
  const Result<TriangleMesh> read =
      read_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\nf 1 2 3 4 5\n");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  const std::vector<Triangle> expected = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}};
  EXPECT_EQ(read->triangles, expected);
}

TEST(ReadObj, NegativeIndicesCountBackFromTheLastVertex) {
  const Result<TriangleMesh> read =
      read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 0 0 1\nf -4 -1 -3\n");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  const std::vector<Triangle> expected = {{0, 1, 2}, {0, 3, 1}};
  EXPECT_EQ(read->triangles, expected);
}

TEST(ReadObj, TextureAndNormalReferencesAndOtherStatementsAreIgnored) {
  const Result<TriangleMesh> read = read_obj(
      "mtllib toy.mtl\no toy\nv 0 0 0 1\nv 1 0 0\nv 0 1 0 0.5 0.5 0.5\nvt 0 0\nvt 1 0\n"
      "vn 0 0 1\ng side\nusemtl red\ns off\nf 1/1/1 2/2/1 3//1\nl 1 2\n");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  ASSERT_EQ(read->triangles.size(), 1u);
  EXPECT_EQ(read->triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(read->vertices.size(), 3u);
}

TEST(ReadObj, FacesMayReferToVerticesDefinedLater) {
  const Result<TriangleMesh> read = read_obj("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_EQ(read->triangles.size(), 1u);
}

TEST(ReadObj, CrLfLineEndingsAreRead) {
  const Result<TriangleMesh> read = read_obj("v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_EQ(read->vertices[1], Vec3(1, 0, 0));
}

TEST(ReadObj, OutOfRangeIndexNamesTheFaceAndLine) {
  const Result<TriangleMesh> read =
      read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n# comment\nf 1 2 7\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.obj:6");
  EXPECT_NE(read.error().message.find("face 2"), std::string::npos) << read.error().message;
  EXPECT_NE(read.error().message.find("vertex 7"), std::string::npos);
}

TEST(ReadObj, NegativeIndexBeforeTheFirstVertexIsAnError) {
  const Result<TriangleMesh> read = read_obj("v 0 0 0\nv 1 0 0\nf -1 -2 -3\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.obj:3");
  EXPECT_NE(read.error().message.find("face 1"), std::string::npos);
}

TEST(ReadObj, ZeroIndexIsAnError) {
  const Result<TriangleMesh> read = read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.obj:4");
}

TEST(ReadObj, NonNumericVertexIsAnError) {
  const Result<TriangleMesh> read = read_obj("v 0 0 0\nv 1,5 0 0\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.obj:2");
}

TEST(ReadObj, InfiniteCoordinateIsAnError) {
  const Result<TriangleMesh> read = read_obj("v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.obj:3");
}

TEST(ReadObj, OverflowingCoordinateIsAnError) {
  const Result<TriangleMesh> read = read_obj("v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.obj:2");
}

TEST(ReadObj, FaceWithTwoVerticesIsAnError) {
  const Result<TriangleMesh> read = read_obj("v 0 0 0\nv 1 0 0\nf 1 2\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.obj:3");
}

TEST(ReadObj, VertexLimitIsALimitError) {
  ReadLimits limits;
  limits.max_vertices = 3;
  const Result<TriangleMesh> read = read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n", limits);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kLimit);
  EXPECT_EQ(read.error().where, "toy.obj:4");
}

TEST(ReadObj, TriangleLimitCountsFannedTriangles) {
  ReadLimits limits;
  limits.max_triangles = 2;
  const Result<TriangleMesh> read =
      read_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0 0\nf 1 2 3 4 5\n", limits);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kLimit);
  EXPECT_EQ(read.error().where, "toy.obj:6");
}

TEST(ReadObj, FileWithoutFacesIsAnInvalidMesh) {
  const Result<TriangleMesh> read = read_obj("v 0 0 0\nv 1 0 0\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kInvalidMesh);
  EXPECT_EQ(read.error().where, "toy.obj");
}

}  // namespace
}  // namespace rolypoly::mesh
