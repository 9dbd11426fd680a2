#pragma once
// An indexed triangle mesh in millimetres. Readers return it as read (STL unwelded: three
// vertices a triangle); validation welds, repairs and reports.

#include <array>
#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace rolypoly::mesh {

using Triangle = std::array<std::uint32_t, 3>;

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<Triangle> triangles;  // counter-clockwise seen from outside

  bool empty() const { return triangles.empty(); }
};

struct BoundingBox {
  Vec3 min{0, 0, 0};
  Vec3 max{0, 0, 0};
  Vec3 size() const { return max - min; }
};

// Box of the vertices referenced by triangles (all vertices when there are no triangles).
BoundingBox bounding_box(const TriangleMesh& mesh);

}  // namespace rolypoly::mesh
