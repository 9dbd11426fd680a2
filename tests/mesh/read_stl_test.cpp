#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

#include "mesh/io_test_helpers.h"
#include "mesh/mesh_reader.h"
#include "mesh/write_stl.h"
#include "support/solids.h"

namespace rolypoly::mesh {
namespace {

using test::io::same_soup;

std::string binary_stl(const TriangleMesh& m) {
  Result<std::string> bytes = binary_stl_bytes(m);
  EXPECT_TRUE(bytes.ok());
  return bytes.ok() ? *bytes : std::string();
}

void set_count(std::string& bytes, std::uint32_t count) {
  for (int i = 0; i < 4; ++i) bytes[80 + i] = static_cast<char>(count >> (8 * i));
}

void set_float(std::string& bytes, std::size_t offset, float value) {
  std::memcpy(bytes.data() + offset, &value, sizeof value);
}

TEST(ReadStl, BinaryBoxReadsBackItsTrianglesUnwelded) {
  const TriangleMesh box = test::box_mesh(Vec3(-1, 2, 0.5), Vec3(4, 3.25, 8));
  const Result<TriangleMesh> read = read_mesh_from_memory(binary_stl(box), "stl", "box.stl");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_EQ(read->triangles.size(), 12u);
  EXPECT_EQ(read->vertices.size(), 36u);
  EXPECT_TRUE(same_soup(*read, box));
}

TEST(ReadStl, BinaryWithSolidHeaderIsReadAsBinary) {
  std::string bytes = binary_stl(test::io::tetrahedron());
  const std::string header = "solid tetra exported by a tool that writes solid in binary";
  std::memcpy(bytes.data(), header.data(), header.size());
  const Result<TriangleMesh> read = read_mesh_from_memory(bytes, "stl", "tetra.stl");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_TRUE(same_soup(*read, test::io::tetrahedron()));
}

TEST(ReadStl, BinaryWithSolidHeaderAndTrailingBytesIsStillBinary) {
  std::string bytes = binary_stl(test::io::tetrahedron());
  const std::string header = "solid tetra\n";
  std::memcpy(bytes.data(), header.data(), header.size());
  bytes += std::string(17, ' ');
  const Result<TriangleMesh> read = read_mesh_from_memory(bytes, "stl", "tetra.stl");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_TRUE(same_soup(*read, test::io::tetrahedron()));
}

TEST(ReadStl, AsciiBoxReadsTheSameTrianglesAsBinary) {
  const TriangleMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(10, 20, 30.5));
  const Result<TriangleMesh> ascii =
      read_mesh_from_memory(test::io::ascii_stl_text(box), "stl", "box.stl");
  const Result<TriangleMesh> binary = read_mesh_from_memory(binary_stl(box), "stl", "box.stl");
  ASSERT_TRUE(ascii.ok()) << ascii.error().describe();
  ASSERT_TRUE(binary.ok()) << binary.error().describe();
  EXPECT_TRUE(same_soup(*ascii, *binary));
  EXPECT_TRUE(same_soup(*ascii, box));
}

TEST(ReadStl, AsciiAndBinaryAgreeOnSpot) {
  const std::filesystem::path spot =
      std::filesystem::path(ROLYPOLY_TEST_DATA_DIR) / "mesh/spot.stl";
  const Result<TriangleMesh> binary = read_mesh(spot);
  ASSERT_TRUE(binary.ok()) << binary.error().describe();
  EXPECT_EQ(binary->triangles.size(), 5856u);
  test::io::TempDir dir;
  test::io::write_bytes(dir / "spot_ascii.stl", test::io::ascii_stl_text(*binary, "spot"));
  const Result<TriangleMesh> ascii = read_mesh(dir / "spot_ascii.stl");
  ASSERT_TRUE(ascii.ok()) << ascii.error().describe();
  // Nine significant digits name each float32 uniquely, but ASCII is read in double:
  // the two agree to float precision.
  EXPECT_TRUE(same_soup(*ascii, *binary, 1e-7));
}

// Load time of a large file is measured by tests/bench (BM_BunnyLoad), not here.
TEST(ReadStl, LargeBinaryFileReadsEveryTriangle) {
  // 600,000 triangles, generated: a strip of boxes written as one binary STL.
  TriangleMesh big;
  for (int i = 0; i < 50000; ++i) {
    const TriangleMesh box = test::box_mesh(Vec3(i, 0, 0), Vec3(i + 0.5, 1, 1));
    const auto base = static_cast<std::uint32_t>(big.vertices.size());
    big.vertices.insert(big.vertices.end(), box.vertices.begin(), box.vertices.end());
    for (auto t : box.triangles) {
      for (auto& v : t) v += base;
      big.triangles.push_back(t);
    }
  }
  test::io::TempDir dir;
  test::io::write_bytes(dir / "big.stl", binary_stl(big));
  const Result<TriangleMesh> read = read_mesh(dir / "big.stl");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_EQ(read->triangles.size(), 600000u);
  EXPECT_TRUE(same_soup(*read, big));
}

TEST(ReadStl, TruncatedBinaryReportsDeclaredAndActualSizes) {
  std::string bytes = binary_stl(test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1)));
  bytes.resize(bytes.size() - 30);
  const Result<TriangleMesh> read = read_mesh_from_memory(bytes, "stl", "toy.stl");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.stl: byte 80");
  EXPECT_NE(read.error().message.find("12 triangles"), std::string::npos) << read.error().message;
  EXPECT_NE(read.error().message.find("truncated"), std::string::npos);
}

TEST(ReadStl, TrailingBytesAfterTheDeclaredTrianglesAreIgnored) {
  std::string bytes = binary_stl(test::io::tetrahedron());
  bytes += "garbage that some exporters leave behind";
  const Result<TriangleMesh> read = read_mesh_from_memory(bytes, "stl", "toy.stl");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_TRUE(same_soup(*read, test::io::tetrahedron()));
}

TEST(ReadStl, CountAboveTheLimitIsALimitErrorBeforeAllocating) {
  std::string bytes(84, '\0');
  set_count(bytes, 0xffffffffu);
  const Result<TriangleMesh> read = read_mesh_from_memory(bytes, "stl", "huge.stl");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kLimit);
  EXPECT_EQ(read.error().where, "huge.stl: byte 80");
}

TEST(ReadStl, TriangleLimitIsConfigurable) {
  ReadLimits limits;
  limits.max_triangles = 3;
  const Result<TriangleMesh> read =
      read_mesh_from_memory(binary_stl(test::io::tetrahedron()), "stl", "tetra.stl", limits);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kLimit);
}

TEST(ReadStl, NanCoordinateIsAnErrorNamingTheTriangleAndByte) {
  std::string bytes = binary_stl(test::io::tetrahedron());
  // Triangle 2, second vertex, y.
  set_float(bytes, 84 + 2 * 50 + 12 + 12 + 4, std::numeric_limits<float>::quiet_NaN());
  const Result<TriangleMesh> read = read_mesh_from_memory(bytes, "stl", "toy.stl");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.stl: byte 184");
  EXPECT_NE(read.error().message.find("triangle 2"), std::string::npos) << read.error().message;
}

TEST(ReadStl, InfiniteCoordinateIsAnError) {
  std::string bytes = binary_stl(test::io::tetrahedron());
  set_float(bytes, 84 + 12, std::numeric_limits<float>::infinity());
  const Result<TriangleMesh> read = read_mesh_from_memory(bytes, "stl", "toy.stl");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.stl: byte 84");
}

TEST(ReadStl, EmptyFileIsAParseError) {
  const Result<TriangleMesh> read = read_mesh_from_memory("", "stl", "empty.stl");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "empty.stl");
}

TEST(ReadStl, ShortGarbageIsAParseError) {
  const Result<TriangleMesh> read = read_mesh_from_memory("\x01\x02garbage", "stl", "junk.stl");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "junk.stl: byte 9");
}

TEST(ReadStl, BinaryWithZeroTrianglesIsAnInvalidMesh) {
  const Result<TriangleMesh> read = read_mesh_from_memory(std::string(84, '\0'), "stl", "z.stl");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kInvalidMesh);
}

TEST(ReadStl, AsciiFacetWithTwoVerticesIsAnErrorAtItsEnd) {
  const std::string text =
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n"
      "endfacet\nendsolid t\n";
  const Result<TriangleMesh> read = read_mesh_from_memory(text, "stl", "t.stl");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "t.stl:7");
  EXPECT_NE(read.error().message.find("line 2"), std::string::npos) << read.error().message;
}

TEST(ReadStl, AsciiEndingInsideAFacetIsTruncated) {
  const std::string text = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0";
  const Result<TriangleMesh> read = read_mesh_from_memory(text, "stl", "t.stl");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "t.stl:5");
}

TEST(ReadStl, AsciiNanCoordinateIsAnErrorAtItsLine) {
  const std::string text =
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 nan 0\n"
      "endloop\nendfacet\nendsolid t\n";
  const Result<TriangleMesh> read = read_mesh_from_memory(text, "stl", "t.stl");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "t.stl:6");
}

TEST(ReadStl, AsciiUnknownKeywordIsAnErrorAtItsLine) {
  const std::string text = "solid t\nfacet normal 0 0 1\nbanana\n";
  const Result<TriangleMesh> read = read_mesh_from_memory(text, "stl", "t.stl");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "t.stl:3");
  EXPECT_NE(read.error().message.find("'banana'"), std::string::npos);
}

TEST(ReadStl, AsciiLineLongerThanTheLimitIsALimitError) {
  ReadLimits limits;
  limits.max_line_bytes = 64;
  const std::string text = "solid t\nfacet normal 0 0 1\n" + std::string(100, ' ') + "x\n";
  const Result<TriangleMesh> read = read_mesh_from_memory(text, "stl", "t.stl", limits);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kLimit);
  EXPECT_EQ(read.error().where, "t.stl:3");
}

TEST(ReadStl, AsciiWithUppercaseKeywordsAndCrLfIsRead) {
  const std::string text =
      "SOLID T\r\nFACET NORMAL 0 0 1\r\nOUTER LOOP\r\nVERTEX 0 0 0\r\nVERTEX 1 0 0\r\n"
      "VERTEX 0 1 0\r\nENDLOOP\r\nENDFACET\r\nENDSOLID T\r\n";
  const Result<TriangleMesh> read = read_mesh_from_memory(text, "stl", "t.stl");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  ASSERT_EQ(read->triangles.size(), 1u);
  EXPECT_EQ(read->vertices[2], Vec3(0, 1, 0));
}

}  // namespace
}  // namespace rolypoly::mesh
