#include "hole_fill.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>

#include <algorithm>
#include <iterator>
#include <limits>
#include <unordered_set>

namespace rolypoly::mesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

// A patch triangle as CGAL records it: indices into the loop.
struct LoopTriangle {
  LoopTriangle(int a, int b, int c) : corner{a, b, c} {}
  int corner[3];
};

double area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return std::uint64_t{a} << 32 | b;
}

// A boundary edge's end: the vertex and the edge (index into topo.boundary_edges).
struct End {
  std::uint32_t vertex;
  std::uint32_t edge;
};

// The loop through boundary edge `first`, run against the triangles' direction; false when
// the edges do not form a simple loop (a vertex with other than two boundary edges).
bool trace_loop(const std::vector<Triangle>& triangles, const MeshTopology& topo,
                const std::vector<End>& ends, std::uint32_t first, std::vector<std::uint8_t>& used,
                std::vector<std::uint32_t>& loop, std::vector<std::uint32_t>& third) {
  const auto corners = [&](std::uint32_t i, std::uint32_t& a, std::uint32_t& b, std::uint32_t& c) {
    const EdgeRef& e = topo.boundary_edges[i];
    const Triangle& t = triangles[e.triangle];
    a = t[e.edge];
    b = t[(e.edge + 1) % 3];
    c = t[(e.edge + 2) % 3];
  };
  std::uint32_t a, b, c;
  corners(first, a, b, c);
  loop.assign(1, b);
  third.assign(1, c);
  used[first] = 1;
  std::uint32_t at = a, from = first;
  while (at != b) {
    if (loop.size() > topo.boundary_edges.size()) return false;
    loop.push_back(at);
    const auto range =
        std::equal_range(ends.begin(), ends.end(), End{at, 0},
                         [](const End& x, const End& y) { return x.vertex < y.vertex; });
    if (range.second - range.first != 2) return false;
    const std::uint32_t next =
        range.first->edge != from ? range.first->edge : (range.first + 1)->edge;
    if (next == from || used[next]) return false;
    used[next] = 1;
    std::uint32_t na, nb, nc;
    corners(next, na, nb, nc);
    third.push_back(nc);
    at = na == at ? nb : na;
    from = next;
  }
  return true;
}

}  // namespace

HoleFilling fill_small_holes(const std::vector<Vec3>& vertices,
                             const std::vector<Triangle>& triangles, const MeshTopology& topo,
                             const HoleBounds& bounds) {
  HoleFilling out;
  if (topo.boundary_edges.empty()) return out;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
  std::vector<double> part_area(topo.parts, 0.0);
  for (std::uint32_t t = 0; t < triangles.size(); ++t) {
    const Vec3 &a = vertices[triangles[t][0]], &b = vertices[triangles[t][1]],
               &c = vertices[triangles[t][2]];
    lo = lo.cwiseMin(a).cwiseMin(b).cwiseMin(c);
    hi = hi.cwiseMax(a).cwiseMax(b).cwiseMax(c);
    if (topo.part_of[t] != kNoTriangle) part_area[topo.part_of[t]] += area(a, b, c);
  }
  out.model_diagonal_mm = (hi - lo).norm();

  std::vector<std::uint8_t> skip_part(topo.parts, 0);
  for (const std::uint32_t t : topo.nonmanifold_edge_triangles) skip_part[topo.part_of[t]] = 1;
  std::vector<End> ends;
  for (std::uint32_t i = 0; i < topo.boundary_edges.size(); ++i) {
    const EdgeRef& e = topo.boundary_edges[i];
    if (skip_part[topo.part_of[e.triangle]]) continue;
    const Triangle& t = triangles[e.triangle];
    ends.push_back({t[e.edge], i});
    ends.push_back({t[(e.edge + 1) % 3], i});
  }
  std::sort(ends.begin(), ends.end(), [](const End& x, const End& y) {
    return x.vertex != y.vertex ? x.vertex < y.vertex : x.edge < y.edge;
  });

  std::unordered_set<std::uint64_t> mesh_edges;  // made when the first patch needs it
  std::vector<std::uint8_t> used(topo.boundary_edges.size(), 0);
  std::vector<std::uint32_t> loop, third;
  std::vector<Point> points, third_points;
  std::vector<LoopTriangle> patch;
  for (const End& start : ends) {
    const std::uint32_t first = start.edge;
    if (used[first]) continue;
    if (!trace_loop(triangles, topo, ends, first, used, loop, third)) continue;
    Hole hole;
    hole.loop = loop;
    Vec3 box_lo = Vec3::Constant(kInf), box_hi = Vec3::Constant(-kInf);
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const Vec3& p = vertices[loop[i]];
      box_lo = box_lo.cwiseMin(p);
      box_hi = box_hi.cwiseMax(p);
      hole.centre += p / static_cast<double>(loop.size());
      hole.perimeter_mm += (vertices[loop[(i + 1) % loop.size()]] - p).norm();
    }
    hole.extent_mm = (box_hi - box_lo).norm();
    if (!(hole.extent_mm <= bounds.extent_share * out.model_diagonal_mm)) {
      out.holes.push_back(std::move(hole));
      continue;
    }

    points.clear();
    third_points.clear();
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const Vec3& p = vertices[loop[i]];
      const Vec3& q = vertices[third[i]];
      points.emplace_back(p.x(), p.y(), p.z());
      third_points.emplace_back(q.x(), q.y(), q.z());
    }
    patch.clear();
    CGAL::Polygon_mesh_processing::triangulate_hole_polyline(points, third_points,
                                                             std::back_inserter(patch));
    hole.outcome = HoleOutcome::kNotFillable;
    if (patch.empty()) {
      out.holes.push_back(std::move(hole));
      continue;
    }
    // The patch runs the loop the way the loop is listed (against the surface's triangles):
    // turn it over if CGAL gave it the other way.
    const int n = static_cast<int>(loop.size());
    bool reversed = false;
    for (const LoopTriangle& t : patch)
      for (int k = 0; k < 3; ++k)
        if (t.corner[k] == 1 && t.corner[(k + 1) % 3] == 0) reversed = true;
    bool touches = false;
    if (mesh_edges.empty())
      for (const Triangle& t : triangles)
        for (int k = 0; k < 3; ++k) mesh_edges.insert(edge_key(t[k], t[(k + 1) % 3]));
    for (LoopTriangle& t : patch) {
      if (reversed) std::swap(t.corner[1], t.corner[2]);
      hole.area_mm2 += area(vertices[loop[t.corner[0]]], vertices[loop[t.corner[1]]],
                            vertices[loop[t.corner[2]]]);
      for (int k = 0; k < 3; ++k) {
        const int x = t.corner[k], y = t.corner[(k + 1) % 3];
        const bool inner = (x - y + n) % n != 1 && (y - x + n) % n != 1;
        if (inner && mesh_edges.count(edge_key(loop[x], loop[y]))) touches = true;
      }
    }
    const std::uint32_t part = topo.part_of[topo.boundary_edges[first].triangle];
    if (!touches) {
      hole.outcome = hole.area_mm2 <= bounds.area_share * part_area[part]
                         ? HoleOutcome::kFilled
                         : HoleOutcome::kTooMuchOfItsShell;
    }
    if (hole.outcome == HoleOutcome::kFilled)
      for (const LoopTriangle& t : patch)
        out.patches.push_back({loop[t.corner[0]], loop[t.corner[1]], loop[t.corner[2]]});
    out.holes.push_back(std::move(hole));
  }
  std::stable_sort(out.holes.begin(), out.holes.end(),
                   [](const Hole& x, const Hole& y) { return x.extent_mm > y.extent_mm; });
  return out;
}

}  // namespace rolypoly::mesh
