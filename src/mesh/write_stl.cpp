#include "mesh/write_stl.h"

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <cstring>

#include "core/atomic_file.h"

namespace rolypoly::mesh {
namespace {

void store_le32(char* p, std::uint32_t v) {
  if constexpr (std::endian::native == std::endian::big) {
    v = (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
  }
  std::memcpy(p, &v, sizeof v);
}

void store_float(char* p, float f) { store_le32(p, std::bit_cast<std::uint32_t>(f)); }

}  // namespace

Result<std::string> binary_stl_bytes(const TriangleMesh& mesh, std::string_view header) {
  if (mesh.triangles.size() > UINT32_MAX) {
    return make_error(ErrorCode::kLimit,
                      fmt::format("{} triangles do not fit in a binary STL (at most {})",
                                  mesh.triangles.size(), UINT32_MAX));
  }
  std::vector<float> xyz(3 * mesh.vertices.size());
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    for (int axis = 0; axis < 3; ++axis) {
      const auto f = static_cast<float>(mesh.vertices[v][axis]);
      if (!std::isfinite(f)) {
        return make_error(ErrorCode::kInvalidArgument,
                          fmt::format("vertex {} has a coordinate ({}) that is not a finite "
                                      "float32; an STL cannot hold it",
                                      v, mesh.vertices[v][axis]));
      }
      xyz[3 * v + axis] = f;
    }
  }
  std::string bytes(84 + 50 * mesh.triangles.size(), '\0');
  // A header starting with "solid" would make readers take the file for ASCII.
  std::string text(header);
  if (text.compare(0, 5, "solid") == 0) text = "binary " + text;
  std::memcpy(bytes.data(), text.data(), std::min<std::size_t>(text.size(), 80));
  store_le32(bytes.data() + 80, static_cast<std::uint32_t>(mesh.triangles.size()));
  char* record = bytes.data() + 84;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t, record += 50) {
    const Triangle& tri = mesh.triangles[t];
    for (std::uint32_t i : tri) {
      if (i >= mesh.vertices.size()) {
        return make_error(ErrorCode::kInvalidArgument,
                          fmt::format("triangle {} refers to vertex {}, but the mesh has {} "
                                      "vertices",
                                      t, i, mesh.vertices.size()),
                          fmt::format("triangle {}", t));
      }
    }
    const Vec3 normal = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]])
                            .cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
    const double length = normal.norm();
    const Vec3 unit = length > 0 ? Vec3(normal / length) : Vec3(0, 0, 0);
    for (int axis = 0; axis < 3; ++axis) {
      store_float(record + 4 * axis, static_cast<float>(unit[axis]));
    }
    for (int corner = 0; corner < 3; ++corner) {
      for (int axis = 0; axis < 3; ++axis) {
        store_float(record + 12 + 12 * corner + 4 * axis, xyz[3 * tri[corner] + axis]);
      }
    }
    // The two attribute bytes stay zero.
  }
  return bytes;
}

Status write_stl(const TriangleMesh& mesh, const std::filesystem::path& path,
                 std::string_view header) {
  Result<std::string> bytes = binary_stl_bytes(mesh, header);
  if (!bytes) {
    Error error = bytes.error();
    error.where = error.where.empty() ? path.string() : path.string() + ": " + error.where;
    return error;
  }
  return write_file_atomically(path, *bytes);
}

}  // namespace rolypoly::mesh
