#include "shell_union.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <unordered_map>

namespace rolypoly::mesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Surface = CGAL::Surface_mesh<Point>;

// One shell as a CGAL surface, its coordinates times `scale`; false when it is not a closed
// manifold surface or has two vertices at one position.
bool to_surface(const std::vector<Vec3>& vertices, const std::vector<Triangle>& shell, double scale,
                Surface& out) {
  std::unordered_map<std::uint32_t, Surface::Vertex_index> local;
  for (const Triangle& t : shell)
    for (const std::uint32_t v : t)
      if (local.find(v) == local.end()) {
        const Vec3 p = vertices[v] * scale;
        local.emplace(v, out.add_vertex(Point(p.x(), p.y(), p.z())));
      }
  std::vector<Point> positions;
  positions.reserve(local.size());
  for (const auto& [v, index] : local) positions.push_back(out.point(index));
  std::sort(positions.begin(), positions.end());
  if (std::adjacent_find(positions.begin(), positions.end()) != positions.end()) return false;
  for (const Triangle& t : shell)
    if (out.add_face(local[t[0]], local[t[1]], local[t[2]]) == Surface::null_face()) return false;
  return CGAL::is_closed(out);
}

}  // namespace

ShellUnion union_of_shells(const std::vector<Vec3>& vertices,
                           const std::vector<std::vector<Triangle>>& shells) {
  ShellUnion out;
  // Scaled by a power of two (exactly) to coordinates under 1, so that no size of model
  // overflows or underflows the constructions.
  double largest = 0.0;
  for (const std::vector<Triangle>& shell : shells)
    for (const Triangle& t : shell)
      for (const std::uint32_t v : t)
        largest = std::max(largest, vertices[v].cwiseAbs().maxCoeff());
  if (!(largest > 0.0) || !std::isfinite(largest)) {
    out.failure = "have no extent";
    return out;
  }
  const int exponent = std::ilogb(largest) + 1;
  try {
    Surface joined;
    for (std::size_t i = 0; i < shells.size(); ++i) {
      Surface next;
      if (!to_surface(vertices, shells[i], std::ldexp(1.0, -exponent), next)) {
        out.failure = "are not closed manifold surfaces on vertices of their own";
        return out;
      }
      if (i == 0) {
        joined = std::move(next);
      } else if (!CGAL::Polygon_mesh_processing::corefine_and_compute_union(joined, next, joined)) {
        out.failure = "have a union that is not a manifold surface";
        return out;
      }
    }
    std::unordered_map<Surface::Vertex_index, std::uint32_t> index;
    for (const Surface::Vertex_index v : joined.vertices()) {
      index.emplace(v, static_cast<std::uint32_t>(out.vertices.size()));
      const Point& p = joined.point(v);
      out.vertices.push_back(std::ldexp(1.0, exponent) * Vec3(p.x(), p.y(), p.z()));
    }
    for (const Surface::Face_index f : joined.faces()) {
      Triangle t{};
      int k = 0;
      for (const Surface::Vertex_index v : CGAL::vertices_around_face(joined.halfedge(f), joined)) {
        if (k == 3) break;
        t[k++] = index[v];
      }
      if (k != 3) {
        out.failure = "have a union with a face that is not a triangle";
        return out;
      }
      out.triangles.push_back(t);
    }
  } catch (const std::exception& e) {
    out.failure = std::string("made the union fail (") + e.what() + ")";
    return out;
  }
  out.joined = !out.triangles.empty();
  if (!out.joined) out.failure = "have an empty union";
  return out;
}

}  // namespace rolypoly::mesh
