#include "mesh/mesh_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mesh/io_test_helpers.h"
#include "mesh/write_stl.h"
#include "support/solids.h"
#include "threemf/threemf_writer.h"

namespace rolypoly::mesh {
namespace {

TEST(ReadMesh, ExtensionIsCaseInsensitive) {
  test::io::TempDir dir;
  test::io::write_bytes(dir / "TOY.OBJ", test::io::obj_text(test::io::tetrahedron()));
  const Result<TriangleMesh> read = read_mesh(dir / "TOY.OBJ");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_EQ(read->triangles, test::io::tetrahedron().triangles);
}

TEST(ReadMesh, UnknownExtensionFallsBackToTheContent) {
  test::io::TempDir dir;
  const TriangleMesh tet = test::io::tetrahedron();
  test::io::write_bytes(dir / "a.mesh", test::io::obj_text(tet));
  test::io::write_bytes(dir / "b.dat", test::io::off_text(tet));
  test::io::write_bytes(dir / "c", test::io::ascii_stl_text(tet));
  test::io::write_bytes(dir / "d.bin", *binary_stl_bytes(tet));
  test::io::write_bytes(dir / "e.zip", *threemf::threemf_bytes({{"tet", tet}}));
  for (const char* name : {"a.mesh", "b.dat", "c", "d.bin", "e.zip"}) {
    const Result<TriangleMesh> read = read_mesh(dir / name);
    ASSERT_TRUE(read.ok()) << name << ": " << read.error().describe();
    EXPECT_TRUE(test::io::same_soup(*read, tet)) << name;
  }
}

TEST(ReadMesh, FileNamedForAnotherFormatIsReadAsWhatItIs) {
  test::io::TempDir dir;
  test::io::write_bytes(dir / "really_an_obj.stl", test::io::obj_text(test::io::tetrahedron()));
  const Result<TriangleMesh> read = read_mesh(dir / "really_an_obj.stl");
  ASSERT_TRUE(read.ok()) << read.error().describe();
  EXPECT_EQ(read->triangles, test::io::tetrahedron().triangles);
}

TEST(ReadMesh, DamagedFileKeepsTheErrorOfItsExtension) {
  test::io::TempDir dir;
  test::io::write_bytes(dir / "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  const Result<TriangleMesh> read = read_mesh(dir / "bad.obj");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().where, (dir / "bad.obj").string() + ":4");
}

TEST(ReadMesh, SniffingTellsEveryFormat) {
  const TriangleMesh tet = test::io::tetrahedron();
  EXPECT_EQ(sniff_mesh_format(test::io::obj_text(tet)), "obj");
  EXPECT_EQ(sniff_mesh_format(test::io::off_text(tet)), "off");
  EXPECT_EQ(sniff_mesh_format(test::io::ascii_stl_text(tet)), "stl");
  EXPECT_EQ(sniff_mesh_format(*binary_stl_bytes(tet, "solid tet")), "stl");
  EXPECT_EQ(sniff_mesh_format("ply\nformat ascii 1.0\n"), "ply");
  EXPECT_EQ(sniff_mesh_format(*threemf::threemf_bytes({{"tet", tet}})), "3mf");
  EXPECT_EQ(sniff_mesh_format("hello world"), "");
}

TEST(ReadMesh, UnrecognisedContentIsUnsupported) {
  test::io::TempDir dir;
  test::io::write_bytes(dir / "notes.txt", "just some notes\n");
  const Result<TriangleMesh> read = read_mesh(dir / "notes.txt");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kUnsupported);
  EXPECT_EQ(read.error().where, (dir / "notes.txt").string());
}

TEST(ReadMesh, MissingFileIsAnIoErrorNamingIt) {
  test::io::TempDir dir;
  const Result<TriangleMesh> read = read_mesh(dir / "absent.stl");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kIo);
  EXPECT_EQ(read.error().where, (dir / "absent.stl").string());
}

TEST(ReadMesh, FolderIsAnIoError) {
  test::io::TempDir dir;
  std::filesystem::create_directory(dir / "folder.stl");
  const Result<TriangleMesh> read = read_mesh(dir / "folder.stl");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kIo);
}

TEST(ReadMesh, FileAboveTheByteLimitIsALimitErrorBeforeReading) {
  test::io::TempDir dir;
  test::io::write_bytes(dir / "tet.obj", test::io::obj_text(test::io::tetrahedron()));
  ReadLimits limits;
  limits.max_file_bytes = 16;
  const Result<TriangleMesh> read = read_mesh(dir / "tet.obj", limits);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kLimit);
  EXPECT_EQ(read.error().where, (dir / "tet.obj").string());
}

TEST(ReadMesh, UnknownFormatNameIsUnsupported) {
  const Result<TriangleMesh> read = read_mesh_from_memory("v 0 0 0", "dxf", "toy.dxf");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kUnsupported);
}

// Every prefix and thousands of random corruptions of a valid file of each format: the
// readers return a value or an error, never crash, and a value is always a valid mesh.
TEST(ReadMesh, TruncatedAndCorruptedFilesGiveErrorsOrValidMeshes) {
  const TriangleMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 2, 3));
  std::vector<std::pair<std::string, std::string>> files = {
      {"stl", *binary_stl_bytes(box)},
      {"stl", test::io::ascii_stl_text(box)},
      {"obj", test::io::obj_text(box)},
      {"off", test::io::off_text(box)},
      {"3mf", *threemf::threemf_bytes({{"box", box}})},
  };
  files.emplace_back("ply",
                     "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                     "property float y\nproperty float z\nelement face 1\n"
                     "property list uchar int vertex_indices\nend_header\n" +
                         std::string(36, '\0') +
                         std::string("\x03\0\0\0\0\x01\0\0\0\x02\0\0\0", 13));
  std::mt19937 random(12345);
  auto check = [](const Result<TriangleMesh>& read, std::string_view format) {
    if (!read.ok()) {
      EXPECT_FALSE(read.error().where.empty()) << format;
      return;
    }
    for (const Triangle& t : read->triangles)
      for (std::uint32_t i : t) ASSERT_LT(i, read->vertices.size()) << format;
    for (const Vec3& v : read->vertices) ASSERT_TRUE(v.allFinite()) << format;
  };
  for (const auto& [format, bytes] : files) {
    for (std::size_t n = 0; n < bytes.size(); n += 1 + bytes.size() / 400) {
      check(read_mesh_from_memory(std::string_view(bytes).substr(0, n), format, "cut"), format);
    }
    for (int trial = 0; trial < 300; ++trial) {
      std::string damaged = bytes;
      const int flips = 1 + static_cast<int>(random() % 8);
      for (int f = 0; f < flips; ++f) {
        damaged[random() % damaged.size()] = static_cast<char>(random() & 0xff);
      }
      check(read_mesh_from_memory(damaged, format, "damaged"), format);
      check(read_mesh_from_memory(damaged, "", "damaged"), format);
    }
  }
}

}  // namespace
}  // namespace rolypoly::mesh
