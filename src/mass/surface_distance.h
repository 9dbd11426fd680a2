#pragma once
// Distance from points to a triangle mesh's surface (an AABB tree over its triangles).

#include <memory>

#include "mesh/triangle_mesh.h"

namespace rolypoly::mass {

class SurfaceDistance {
 public:
  explicit SurfaceDistance(const mesh::TriangleMesh& surface);
  ~SurfaceDistance();
  SurfaceDistance(const SurfaceDistance&) = delete;
  SurfaceDistance& operator=(const SurfaceDistance&) = delete;

  double squared_distance(const Vec3& p) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace rolypoly::mass
