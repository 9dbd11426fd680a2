#include <gtest/gtest.h>

#include "mesh/io_test_helpers.h"
#include "mesh/mesh_reader.h"
#include "support/solids.h"

namespace rolypoly::mesh {
namespace {

Result<TriangleMesh> read_off(std::string_view text, const ReadLimits& limits = {}) {
  return read_mesh_from_memory(text, "off", "toy.off", limits);
}

TEST(ReadOff, BoxRoundTrips) {
  const TriangleMesh box = test::box_mesh(Vec3(0, -2, 1), Vec3(5.5, 2, 3));
  const Result<TriangleMesh> read = read_off(test::io::off_text(box));
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_EQ(read->vertices, box.vertices);
  EXPECT_EQ(read->triangles, box.triangles);
}

TEST(ReadOff, CommentsColoursAndCountsOnTheHeaderLineAreAccepted) {
  const Result<TriangleMesh> read = read_off(
      "COFF 4 2 0 # counts here\n# a comment\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n"
      "1 1 0 0 0 255 255\n\n0 1 0 1 1 1 1\n4 0 1 2 3 0.5 0.5 0.5\n3 0 2 1\n");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  const std::vector<Triangle> expected = {{0, 1, 2}, {0, 2, 3}, {0, 2, 1}};
  EXPECT_EQ(read->triangles, expected);
}

TEST(ReadOff, OutOfRangeIndexNamesTheFaceAndLine) {
  const Result<TriangleMesh> read = read_off("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 3\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.off:7");
  EXPECT_NE(read.error().message.find("face 1"), std::string::npos) << read.error().message;
}

TEST(ReadOff, CountsLargerThanTheFileAreRefusedBeforeAllocating) {
  const Result<TriangleMesh> read = read_off("OFF\n10000000 10000000 0\n0 0 0\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.off:2");
}

TEST(ReadOff, VertexCountAboveTheLimitIsALimitError) {
  const Result<TriangleMesh> read = read_off("OFF\n99999999999 1 0\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kLimit);
  EXPECT_EQ(read.error().where, "toy.off:2");
}

TEST(ReadOff, TruncatedFileNamesWhatIsMissing) {
  const Result<TriangleMesh> read =
      read_off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n" + std::string(40, '#') + "\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_NE(read.error().message.find("face 1 of 1"), std::string::npos) << read.error().message;
  EXPECT_EQ(read.error().where, "toy.off:6");
}

TEST(ReadOff, NanCoordinateIsAnError) {
  const Result<TriangleMesh> read = read_off("OFF\n3 1 0\n0 0 0\n1 NaN 0\n0 1 0\n3 0 1 2\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.off:4");
}

TEST(ReadOff, FourDimensionalOffIsUnsupported) {
  const Result<TriangleMesh> read = read_off("4OFF\n1 0 0\n0 0 0 0\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kUnsupported);
  EXPECT_EQ(read.error().where, "toy.off:1");
}

TEST(ReadOff, BinaryOffIsUnsupported) {
  const Result<TriangleMesh> read = read_off("OFF BINARY\n\x01\x02");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kUnsupported);
}

TEST(ReadOff, MissingHeaderIsAParseError) {
  const Result<TriangleMesh> read = read_off("3 1 0\n0 0 0\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.off:1");
}

}  // namespace
}  // namespace rolypoly::mesh
