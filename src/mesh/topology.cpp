#include "topology.h"

#include <algorithm>
#include <numeric>

namespace rolypoly::mesh {
namespace {

// Triangles around each vertex, as (triangle, corner) in CSR form.
struct VertexStars {
  std::vector<std::uint32_t> begin;   // vertex_count + 1 offsets
  std::vector<std::uint32_t> corner;  // 3 * triangle + corner index
};

bool collapsed(const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[2] == t[0]; }

VertexStars build_stars(std::size_t vertex_count, const std::vector<Triangle>& triangles) {
  VertexStars s;
  s.begin.assign(vertex_count + 1, 0);
  for (const Triangle& t : triangles)
    if (!collapsed(t))
      for (const std::uint32_t v : t) ++s.begin[v + 1];
  std::partial_sum(s.begin.begin(), s.begin.end(), s.begin.begin());
  s.corner.resize(s.begin.back());
  std::vector<std::uint32_t> fill(s.begin.begin(), s.begin.end() - 1);
  for (std::uint32_t t = 0; t < triangles.size(); ++t)
    if (!collapsed(triangles[t]))
      for (std::uint32_t c = 0; c < 3; ++c) s.corner[fill[triangles[t][c]]++] = 3 * t + c;
  return s;
}

struct StarEdge {
  std::uint32_t other;  // the edge's other vertex
  std::uint32_t triangle;
  std::uint8_t edge;  // edge index in the triangle
  bool from_here;     // the triangle runs the edge away from the star's vertex
};

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

MeshTopology analyse_topology(std::size_t vertex_count, const std::vector<Triangle>& triangles) {
  MeshTopology topo;
  std::vector<std::uint32_t> part_parent(triangles.size());
  std::iota(part_parent.begin(), part_parent.end(), 0u);
  const auto join = [&](std::uint32_t a, std::uint32_t b) {
    a = find_root(part_parent, a);
    b = find_root(part_parent, b);
    if (a != b) part_parent[std::max(a, b)] = std::min(a, b);
  };
  topo.neighbor.assign(triangles.size(), {kNoTriangle, kNoTriangle, kNoTriangle});
  topo.same_direction.assign(triangles.size(), 0);
  const VertexStars stars = build_stars(vertex_count, triangles);

  std::vector<StarEdge> edges;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> fan_links;  // (other vertex, slot)
  std::vector<std::uint32_t> parent;
  for (std::uint32_t u = 0; u < vertex_count; ++u) {
    const std::uint32_t b = stars.begin[u], e = stars.begin[u + 1];
    if (b == e) continue;

    // Each undirected edge (u, w) is handled at its smaller vertex u.
    edges.clear();
    fan_links.clear();
    for (std::uint32_t k = b; k < e; ++k) {
      const std::uint32_t t = stars.corner[k] / 3, c = stars.corner[k] % 3;
      const std::uint32_t next = triangles[t][(c + 1) % 3], prev = triangles[t][(c + 2) % 3];
      if (next > u) edges.push_back({next, t, static_cast<std::uint8_t>(c), true});
      if (prev > u) edges.push_back({prev, t, static_cast<std::uint8_t>((c + 2) % 3), false});
      fan_links.emplace_back(next, k - b);
      fan_links.emplace_back(prev, k - b);
    }
    std::sort(edges.begin(), edges.end(), [](const StarEdge& x, const StarEdge& y) {
      return x.other != y.other ? x.other < y.other : x.triangle < y.triangle;
    });
    for (std::size_t i = 0; i < edges.size();) {
      std::size_t j = i + 1;
      while (j < edges.size() && edges[j].other == edges[i].other) ++j;
      const StarEdge& x = edges[i];
      if (j - i == 1) {
        topo.boundary_edges.push_back({x.triangle, x.edge});
      } else if (j - i == 2) {
        const StarEdge& y = edges[i + 1];
        join(x.triangle, y.triangle);
        topo.neighbor[x.triangle][x.edge] = y.triangle;
        topo.neighbor[y.triangle][y.edge] = x.triangle;
        if (x.from_here == y.from_here) {
          topo.same_direction[x.triangle] |= 1u << x.edge;
          topo.same_direction[y.triangle] |= 1u << y.edge;
          ++topo.inconsistent_edges;
        }
      } else {
        topo.nonmanifold_edges.push_back({x.triangle, x.edge});
        for (std::size_t k = i; k < j; ++k) {
          topo.nonmanifold_edge_triangles.push_back(edges[k].triangle);
          join(x.triangle, edges[k].triangle);
        }
      }
      i = j;
    }

    // Fans: the triangles around u joined through the edges they share.
    const std::uint32_t n = e - b;
    if (n < 2) continue;
    parent.resize(n);
    std::iota(parent.begin(), parent.end(), 0u);
    std::sort(fan_links.begin(), fan_links.end());
    std::uint32_t fans = n;
    for (std::size_t i = 1; i < fan_links.size(); ++i) {
      if (fan_links[i].first != fan_links[i - 1].first) continue;
      const std::uint32_t ra = find_root(parent, fan_links[i].second);
      const std::uint32_t rb = find_root(parent, fan_links[i - 1].second);
      if (ra != rb) {
        parent[ra] = rb;
        --fans;
      }
    }
    if (fans > 1) topo.nonmanifold_vertices.push_back(u);
  }
  topo.part_of.assign(triangles.size(), kNoTriangle);
  for (std::uint32_t t = 0; t < triangles.size(); ++t) {
    if (collapsed(triangles[t])) continue;
    const std::uint32_t root = find_root(part_parent, t);
    // Roots are the smallest triangle of their part, so they are labelled first.
    topo.part_of[t] = root == t ? static_cast<std::uint32_t>(topo.parts++) : topo.part_of[root];
  }
  std::sort(topo.nonmanifold_edge_triangles.begin(), topo.nonmanifold_edge_triangles.end());
  topo.nonmanifold_edge_triangles.erase(
      std::unique(topo.nonmanifold_edge_triangles.begin(), topo.nonmanifold_edge_triangles.end()),
      topo.nonmanifold_edge_triangles.end());
  return topo;
}

}  // namespace rolypoly::mesh
