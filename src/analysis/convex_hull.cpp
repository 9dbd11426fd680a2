// The only translation unit with CGAL's convex_hull_3.
#include "analysis/convex_hull.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <cstring>
#include <unordered_map>

namespace rolypoly::analysis {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

struct Key {
  double x, y, z;
  bool operator==(const Key& o) const { return std::memcmp(this, &o, sizeof(Key)) == 0; }
};
struct KeyHash {
  std::size_t operator()(const Key& k) const {
    std::uint64_t h[3];
    std::memcpy(h, &k, sizeof h);
    return static_cast<std::size_t>(h[0] * 0x9E3779B97F4A7C15ull ^
                                    (h[1] + 0x7F4A7C15ull) * 0xBF58476D1CE4E5B9ull ^
                                    h[2] * 0x94D049BB133111EBull);
  }
};

}  // namespace

ConvexHull convex_hull(const std::vector<Vec3>& points) {
  ConvexHull hull;
  if (points.size() < 4) return hull;
  std::vector<Point> pts;
  pts.reserve(points.size());
  for (const Vec3& p : points) pts.emplace_back(p.x(), p.y(), p.z());
  Mesh sm;
  CGAL::convex_hull_3(pts.begin(), pts.end(), sm);
  if (sm.number_of_faces() < 4) return hull;

  // The hull's points are copies of input points: find their indices by exact coordinates.
  std::unordered_map<Key, std::uint32_t, KeyHash> index;
  index.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    index.try_emplace(Key{points[i].x(), points[i].y(), points[i].z()},
                      static_cast<std::uint32_t>(i));

  std::unordered_map<std::uint32_t, std::uint32_t> local;  // surface-mesh vertex → hull vertex
  for (Mesh::Vertex_index v : sm.vertices()) {
    const Point& p = sm.point(v);
    local[static_cast<std::uint32_t>(v)] = static_cast<std::uint32_t>(hull.vertices.size());
    hull.vertices.emplace_back(p.x(), p.y(), p.z());
    const auto it = index.find(Key{p.x(), p.y(), p.z()});
    hull.source.push_back(it == index.end() ? 0u : it->second);
  }
  hull.neighbour_begin.reserve(hull.vertices.size() + 1);
  for (Mesh::Vertex_index v : sm.vertices()) {
    hull.neighbour_begin.push_back(static_cast<std::uint32_t>(hull.neighbours.size()));
    for (Mesh::Vertex_index u : CGAL::vertices_around_target(sm.halfedge(v), sm))
      hull.neighbours.push_back(local[static_cast<std::uint32_t>(u)]);
  }
  hull.neighbour_begin.push_back(static_cast<std::uint32_t>(hull.neighbours.size()));
  hull.faces = sm.number_of_faces();
  return hull;
}

Support support(const ConvexHull& hull, const Vec3& n, const Vec3& origin, std::uint32_t start) {
  assert(!hull.empty() && start < hull.vertices.size());
  std::uint32_t v = start;
  double best = hull.vertices[v].dot(n);
  for (;;) {
    std::uint32_t next = v;
    for (std::uint32_t k = hull.neighbour_begin[v]; k < hull.neighbour_begin[v + 1]; ++k) {
      const std::uint32_t u = hull.neighbours[k];
      const double value = hull.vertices[u].dot(n);
      if (value > best) {
        best = value;
        next = u;
      }
    }
    if (next == v) break;
    v = next;
  }
  return {v, best - origin.dot(n)};
}

}  // namespace rolypoly::analysis
