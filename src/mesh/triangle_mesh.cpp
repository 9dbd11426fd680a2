#include "mesh/triangle_mesh.h"

#include <limits>

namespace rolypoly::mesh {

BoundingBox bounding_box(const TriangleMesh& mesh) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  BoundingBox box{Vec3(kInf, kInf, kInf), Vec3(-kInf, -kInf, -kInf)};
  auto grow = [&box](const Vec3& p) {
    box.min = box.min.cwiseMin(p);
    box.max = box.max.cwiseMax(p);
  };
  if (mesh.triangles.empty()) {
    for (const Vec3& p : mesh.vertices) grow(p);
  } else {
    for (const Triangle& t : mesh.triangles)
      for (std::uint32_t i : t) grow(mesh.vertices[i]);
  }
  if (box.min.x() > box.max.x()) return BoundingBox{};
  return box;
}

}  // namespace rolypoly::mesh
