#pragma once
// Helpers for the mesh and 3MF reader/writer tests: a temporary folder, files, meshes
// written in each text format, and comparing meshes triangle by triangle.

#include <gtest/gtest.h>
#include <stdlib.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "mesh/triangle_mesh.h"

namespace rolypoly::test::io {

// A fresh folder, removed with everything in it at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "rolypoly-meshio-XXXXXX");
    path_ = ::mkdtemp(pattern.data()) ? std::filesystem::path(pattern) : std::filesystem::path();
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ignored;
    if (!path_.empty()) std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(std::string_view name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline void write_bytes(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

inline mesh::TriangleMesh tetrahedron() {
  mesh::TriangleMesh tet;
  tet.vertices = {Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(0, 5, 0), Vec3(0, 0, 7)};
  tet.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return tet;
}

using Soup = std::vector<std::array<Vec3, 3>>;

// The corners of every triangle, in order: equal soups are the same surface whatever
// the vertex sharing.
inline Soup soup(const mesh::TriangleMesh& m) {
  Soup out;
  for (const mesh::Triangle& t : m.triangles) {
    out.push_back({m.vertices.at(t[0]), m.vertices.at(t[1]), m.vertices.at(t[2])});
  }
  return out;
}

inline ::testing::AssertionResult same_soup(const mesh::TriangleMesh& a,
                                            const mesh::TriangleMesh& b, double tolerance = 0) {
  const Soup sa = soup(a);
  const Soup sb = soup(b);
  if (sa.size() != sb.size()) {
    return ::testing::AssertionFailure() << sa.size() << " triangles vs " << sb.size();
  }
  for (std::size_t t = 0; t < sa.size(); ++t) {
    for (int c = 0; c < 3; ++c) {
      if ((sa[t][c] - sb[t][c]).norm() > tolerance) {
        return ::testing::AssertionFailure()
               << "triangle " << t << " corner " << c << ": (" << sa[t][c].transpose() << ") vs ("
               << sb[t][c].transpose() << ")";
      }
    }
  }
  return ::testing::AssertionSuccess();
}

inline std::string obj_text(const mesh::TriangleMesh& m) {
  std::ostringstream out;
  out.precision(17);
  out << "# test mesh\n";
  for (const Vec3& v : m.vertices) out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const mesh::Triangle& t : m.triangles) {
    out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  }
  return out.str();
}

inline std::string off_text(const mesh::TriangleMesh& m) {
  std::ostringstream out;
  out.precision(17);
  out << "OFF\n" << m.vertices.size() << ' ' << m.triangles.size() << " 0\n";
  for (const Vec3& v : m.vertices) out << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const mesh::Triangle& t : m.triangles) {
    out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  }
  return out.str();
}

inline std::string ascii_stl_text(const mesh::TriangleMesh& m, std::string_view name = "test") {
  std::ostringstream out;
  out.precision(9);  // enough for float32 to read back exactly
  out << "solid " << name << '\n';
  for (const mesh::Triangle& t : m.triangles) {
    out << "  facet normal 0 0 0\n    outer loop\n";
    for (std::uint32_t i : t) {
      const Vec3& v = m.vertices[i];
      out << "      vertex " << static_cast<float>(v.x()) << ' ' << static_cast<float>(v.y()) << ' '
          << static_cast<float>(v.z()) << '\n';
    }
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid " << name << '\n';
  return out.str();
}

}  // namespace rolypoly::test::io
