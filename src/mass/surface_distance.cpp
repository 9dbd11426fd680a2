// The only translation unit with CGAL's AABB tree templates (builds run on 2 cores).
#include "surface_distance.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <vector>

namespace rolypoly::mass {
namespace {

// Distances need no exact predicates: Simple_cartesian<double> is the fast kernel for it.
using K = CGAL::Simple_cartesian<double>;
using Triangle3 = K::Triangle_3;
using Iterator = std::vector<Triangle3>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, Iterator>;
using Traits = CGAL::AABB_traits<K, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;

}  // namespace

struct SurfaceDistance::Tree {
  std::vector<Triangle3> triangles;
  mass::Tree tree;
};

SurfaceDistance::SurfaceDistance(const mesh::TriangleMesh& surface)
    : tree_(std::make_unique<Tree>()) {
  tree_->triangles.reserve(surface.triangles.size());
  auto point = [&](std::uint32_t i) {
    const Vec3& v = surface.vertices[i];
    return K::Point_3(v.x(), v.y(), v.z());
  };
  for (const mesh::Triangle& t : surface.triangles) {
    Triangle3 tri(point(t[0]), point(t[1]), point(t[2]));
    if (!tri.is_degenerate()) tree_->triangles.push_back(tri);
  }
  tree_->tree.insert(tree_->triangles.begin(), tree_->triangles.end());
  tree_->tree.build();
  tree_->tree.accelerate_distance_queries();
}

SurfaceDistance::~SurfaceDistance() = default;

double SurfaceDistance::squared_distance(const Vec3& p) const {
  return tree_->tree.squared_distance(K::Point_3(p.x(), p.y(), p.z()));
}

}  // namespace rolypoly::mass
