#pragma once
// The convex hull of a point set as a vertex graph, and the support function over it:
// h(n) = max over the hull of p·n. The only use of CGAL's convex_hull_3 (one translation
// unit: builds run on 2 cores).

#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace rolypoly::analysis {

struct ConvexHull {
  std::vector<Vec3> vertices;
  std::vector<std::uint32_t> source;           // index of each vertex in the input points
  std::vector<std::uint32_t> neighbour_begin;  // CSR: neighbours of v are
  std::vector<std::uint32_t> neighbours;       //   neighbours[neighbour_begin[v] .. [v + 1])
  std::size_t faces = 0;

  bool empty() const { return vertices.empty(); }
};

// Precondition: the points span three dimensions (a solid's vertices do). Returns an empty
// hull for fewer than four points or a flat set.
ConvexHull convex_hull(const std::vector<Vec3>& points);

struct Support {
  std::uint32_t vertex = 0;
  double value = 0.0;  // max over the hull of (p − origin)·n
};

// The hull vertex farthest along n from `origin`, by ascent over the vertex graph from
// `start` (on a convex polytope a vertex no neighbour improves on is the global maximum).
// Nearby directions give nearby answers, so passing the previous answer makes sweeps cheap.
// Precondition: !hull.empty(), start < hull.vertices.size().
Support support(const ConvexHull& hull, const Vec3& n, const Vec3& origin, std::uint32_t start = 0);

}  // namespace rolypoly::analysis
