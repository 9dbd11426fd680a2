#include <fmt/format.h>
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <limits>

#include "mesh/io_test_helpers.h"
#include "mesh/mesh_reader.h"
#include "support/solids.h"

namespace rolypoly::mesh {
namespace {

Result<TriangleMesh> read_ply(std::string_view bytes, const ReadLimits& limits = {}) {
  return read_mesh_from_memory(bytes, "ply", "toy.ply", limits);
}

template <class T>
void put(std::string& out, T value, bool big_endian) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
  }
  out.append(raw, sizeof(T));
}

std::string fmt_number(double v) { return fmt::format("{}", v); }

// A PLY with an extra property on each element and an extra element between them, in
// the given format; coordinates as float or double.
std::string ply_bytes(const TriangleMesh& m, std::string_view format, bool doubles = false) {
  const bool binary = format != "ascii";
  const bool big = format == "binary_big_endian";
  std::string out = "ply\nformat " + std::string(format) + " 1.0\ncomment made by a test\n";
  out += "element vertex " + std::to_string(m.vertices.size()) + "\n";
  const char* coordinate = doubles ? "double" : "float";
  out += std::string("property ") + coordinate + " x\nproperty " + coordinate + " y\n";
  out += "property uchar red\nproperty " + std::string(coordinate) + " z\n";
  out += "element edge 1\nproperty int vertex1\nproperty int vertex2\n";
  out += "element face " + std::to_string(m.triangles.size()) + "\n";
  out += "property list uchar uint vertex_indices\nproperty list uchar float texcoord\n";
  out += "property short flags\nend_header\n";
  for (const Vec3& v : m.vertices) {
    if (!binary) {
      out += fmt_number(v.x()) + " " + fmt_number(v.y()) + " 200 " + fmt_number(v.z()) + "\n";
      continue;
    }
    auto coord = [&](double c) {
      if (doubles) {
        put<double>(out, c, big);
      } else {
        put<float>(out, static_cast<float>(c), big);
      }
    };
    coord(v.x());
    coord(v.y());
    put<std::uint8_t>(out, 200, big);
    coord(v.z());
  }
  if (binary) {
    put<std::int32_t>(out, 0, big);
    put<std::int32_t>(out, 1, big);
  } else {
    out += "0 1\n";
  }
  for (const Triangle& t : m.triangles) {
    if (!binary) {
      out += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) +
             " 2 0.5 0.25 -7\n";
      continue;
    }
    put<std::uint8_t>(out, 3, big);
    for (std::uint32_t i : t) put<std::uint32_t>(out, i, big);
    put<std::uint8_t>(out, 2, big);
    put<float>(out, 0.5f, big);
    put<float>(out, 0.25f, big);
    put<std::int16_t>(out, -7, big);
  }
  return out;
}

class PlyFormats : public ::testing::TestWithParam<const char*> {};

TEST_P(PlyFormats, BoxRoundTripsSkippingOtherPropertiesAndElements) {
  const TriangleMesh box = test::box_mesh(Vec3(-2, 0.5, 1), Vec3(4, 8.25, 3.75));
  const Result<TriangleMesh> read = read_ply(ply_bytes(box, GetParam()));
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_EQ(read->vertices, box.vertices);
  EXPECT_EQ(read->triangles, box.triangles);
}

TEST_P(PlyFormats, DoubleCoordinatesAreRead) {
  TriangleMesh tet = test::io::tetrahedron();
  tet.vertices[3] = Vec3(0.1, 0.2, 7.3);  // not exact in float
  const Result<TriangleMesh> read = read_ply(ply_bytes(tet, GetParam(), true));
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_EQ(read->vertices, tet.vertices);
}

TEST_P(PlyFormats, FaceIndexOutOfRangeNamesTheFace) {
  TriangleMesh tet = test::io::tetrahedron();
  tet.triangles[2][1] = 4;
  const Result<TriangleMesh> read = read_ply(ply_bytes(tet, GetParam()));
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_NE(read.error().message.find("face 2 refers to vertex 4"), std::string::npos)
      << read.error().message;
  EXPECT_EQ(read.error().where.rfind("toy.ply", 0), 0u);
}

TEST_P(PlyFormats, TruncatedDataIsAnError) {
  std::string bytes = ply_bytes(test::io::tetrahedron(), GetParam());
  bytes.resize(bytes.size() - 12);
  const Result<TriangleMesh> read = read_ply(bytes);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_NE(read.error().message.find("truncated"), std::string::npos) << read.error().message;
}

INSTANTIATE_TEST_SUITE_P(ReadPly, PlyFormats,
                         ::testing::Values("ascii", "binary_little_endian", "binary_big_endian"));

TEST(ReadPly, TruncatedBinaryNamesTheByte) {
  std::string bytes = ply_bytes(test::io::tetrahedron(), "binary_little_endian");
  bytes.resize(bytes.size() - 3);
  const Result<TriangleMesh> read = read_ply(bytes);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().where, "toy.ply: byte " + std::to_string(bytes.size() - 3));
}

TEST(ReadPly, AsciiNanCoordinateIsAnErrorAtItsLine) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n";
  const Result<TriangleMesh> read = read_ply(text);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.ply:11");
}

TEST(ReadPly, LyingVertexCountIsRefusedBeforeAllocating) {
  const std::string text =
      "ply\nformat binary_little_endian 1.0\nelement vertex 19000000\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n" +
      std::string(40, '\0');
  const Result<TriangleMesh> read = read_ply(text);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.ply:3");
}

TEST(ReadPly, VertexCountAboveTheLimitIsALimitError) {
  ReadLimits limits;
  limits.max_vertices = 3;
  const Result<TriangleMesh> read = read_ply(ply_bytes(test::io::tetrahedron(), "ascii"), limits);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kLimit);
  EXPECT_EQ(read.error().where, "toy.ply:4");
}

TEST(ReadPly, HugeListCountIsAnErrorNotAnAllocation) {
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uint int vertex_indices\nend_header\n";
  for (int i = 0; i < 9; ++i) put<float>(bytes, 0.0f, false);
  put<std::uint32_t>(bytes, 0xfffffff0u, false);
  const Result<TriangleMesh> read = read_ply(bytes);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
}

TEST(ReadPly, MissingEndHeaderIsAParseError) {
  const Result<TriangleMesh> read = read_ply("ply\nformat ascii 1.0\nelement vertex 3\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.ply:3");
}

TEST(ReadPly, UnknownFormatIsUnsupported) {
  const Result<TriangleMesh> read = read_ply("ply\nformat binary_middle_endian 1.0\nend_header\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kUnsupported);
  EXPECT_EQ(read.error().where, "toy.ply:2");
}

TEST(ReadPly, VertexWithoutZIsAParseError) {
  const Result<TriangleMesh> read = read_ply(
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "element face 0\nproperty list uchar int vertex_indices\nend_header\n0 0\n");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParse);
  EXPECT_EQ(read.error().where, "toy.ply:3");
}

TEST(ReadPly, CrLfHeaderIsRead) {
  std::string text =
      "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\nproperty float y\r\n"
      "property float z\r\nelement face 1\r\nproperty list uchar int vertex_index\r\n"
      "end_header\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n";
  const Result<TriangleMesh> read = read_ply(text);
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_EQ(read->triangles.size(), 1u);
}

}  // namespace
}  // namespace rolypoly::mesh
