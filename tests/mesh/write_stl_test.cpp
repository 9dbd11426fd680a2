#include "mesh/write_stl.h"

#include <gtest/gtest.h>

#include <cstring>

#include "mesh/io_test_helpers.h"
#include "mesh/mesh_reader.h"
#include "support/solids.h"

namespace rolypoly::mesh {
namespace {

TEST(WriteStl, WrittenBoxReadsBackAsTheSameTriangles) {
  test::io::TempDir dir;
  const TriangleMesh box = test::box_mesh(Vec3(-3, 0.25, 1), Vec3(7.5, 2, 40));
  ASSERT_TRUE(write_stl(box, dir / "box.stl").ok());
  const Result<TriangleMesh> read = read_mesh(dir / "box.stl");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_TRUE(test::io::same_soup(*read, box));
  EXPECT_EQ(std::filesystem::file_size(dir / "box.stl"), 84u + 50u * 12u);
}

TEST(WriteStl, CoordinatesAreRoundedToFloat) {
  test::io::TempDir dir;
  TriangleMesh tet = test::io::tetrahedron();
  tet.vertices[3] = Vec3(0.1, 0.2, 0.3);
  ASSERT_TRUE(write_stl(tet, dir / "tet.stl").ok());
  const Result<TriangleMesh> read = read_mesh(dir / "tet.stl");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_TRUE(test::io::same_soup(*read, tet, 1e-7));
}

TEST(WriteStl, NormalsAreUnitAndFollowTheVertexOrder) {
  const Result<std::string> bytes = binary_stl_bytes(test::io::tetrahedron());
  ASSERT_TRUE(bytes.ok());
  float normal[3];
  std::memcpy(normal, bytes->data() + 84, sizeof normal);  // triangle {0, 2, 1}: -z
  EXPECT_FLOAT_EQ(normal[0], 0.0f);
  EXPECT_FLOAT_EQ(normal[1], 0.0f);
  EXPECT_FLOAT_EQ(normal[2], -1.0f);
}

TEST(WriteStl, HeaderStartingWithSolidIsPrefixedSoReadersSeeBinary) {
  const Result<std::string> bytes = binary_stl_bytes(test::io::tetrahedron(), "solid tetra");
  ASSERT_TRUE(bytes.ok());
  EXPECT_EQ(bytes->substr(0, 18), "binary solid tetra");
}

TEST(WriteStl, ReplacingAFileLeavesNoTemporaryFileBehind) {
  test::io::TempDir dir;
  test::io::write_bytes(dir / "toy.stl", "old content");
  ASSERT_TRUE(write_stl(test::io::tetrahedron(), dir / "toy.stl").ok());
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1);
  EXPECT_EQ(std::filesystem::file_size(dir / "toy.stl"), 84u + 4u * 50u);
}

TEST(WriteStl, MissingFolderIsAnIoErrorNamingThePath) {
  test::io::TempDir dir;
  const std::filesystem::path path = dir / "no-such-folder" / "toy.stl";
  const Status status = write_stl(test::io::tetrahedron(), path);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, ErrorCode::kIo);
  EXPECT_EQ(status.error().where, path.string());
}

TEST(WriteStl, OutOfRangeIndexIsRefusedAndTheOldFileKept) {
  test::io::TempDir dir;
  test::io::write_bytes(dir / "toy.stl", "old content");
  TriangleMesh tet = test::io::tetrahedron();
  tet.triangles[1][2] = 9;
  const Status status = write_stl(tet, dir / "toy.stl");
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(status.error().where.find("triangle 1"), std::string::npos);
  EXPECT_EQ(test::io::read_bytes(dir / "toy.stl"), "old content");
}

TEST(WriteStl, CoordinateBeyondFloatRangeIsRefused) {
  TriangleMesh tet = test::io::tetrahedron();
  tet.vertices[0].x() = 1e300;
  const Result<std::string> bytes = binary_stl_bytes(tet);
  ASSERT_FALSE(bytes.ok());
  EXPECT_EQ(bytes.error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace rolypoly::mesh
