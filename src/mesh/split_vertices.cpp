#include "split_vertices.h"

#include <algorithm>
#include <numeric>
#include <unordered_map>
#include <utility>

namespace rolypoly::mesh {
namespace {

constexpr std::uint32_t kNoNewVertex = 0xffffffffu;

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

std::vector<std::uint32_t> split_fans(std::vector<Vec3>& vertices, std::vector<Triangle>& triangles,
                                      const std::vector<std::uint32_t>& nonmanifold) {
  std::vector<std::uint32_t> copy_of;
  if (nonmanifold.empty()) return copy_of;
  std::unordered_map<std::uint32_t, std::uint32_t> slot_of;
  for (const std::uint32_t v : nonmanifold)
    slot_of.emplace(v, static_cast<std::uint32_t>(slot_of.size()));

  // The corners (3 t + c) at each listed vertex, grouped by vertex in triangle order.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> corners;  // (slot, corner)
  for (std::uint32_t t = 0; t < triangles.size(); ++t)
    for (std::uint32_t c = 0; c < 3; ++c)
      if (const auto it = slot_of.find(triangles[t][c]); it != slot_of.end())
        corners.emplace_back(it->second, 3 * t + c);
  std::stable_sort(corners.begin(), corners.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });

  // Fans from the original indices first; the renaming comes after, so that a triangle with
  // two listed corners links both of its stars by the names they had.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> renames;  // (corner, new vertex)
  std::vector<std::pair<std::uint32_t, std::uint32_t>> links;    // (other vertex, fan slot)
  std::vector<std::uint32_t> parent, fan_vertex;
  for (std::size_t b = 0; b < corners.size();) {
    std::size_t e = b;
    while (e < corners.size() && corners[e].first == corners[b].first) ++e;
    const std::uint32_t n = static_cast<std::uint32_t>(e - b);
    const std::uint32_t vertex = triangles[corners[b].second / 3][corners[b].second % 3];
    links.clear();
    for (std::uint32_t k = 0; k < n; ++k) {
      const std::uint32_t t = corners[b + k].second / 3, c = corners[b + k].second % 3;
      links.emplace_back(triangles[t][(c + 1) % 3], k);
      links.emplace_back(triangles[t][(c + 2) % 3], k);
    }
    std::sort(links.begin(), links.end());
    parent.resize(n);
    std::iota(parent.begin(), parent.end(), 0u);
    for (std::size_t i = 1; i < links.size(); ++i) {
      if (links[i].first != links[i - 1].first) continue;
      const std::uint32_t ra = find_root(parent, links[i].second);
      const std::uint32_t rb = find_root(parent, links[i - 1].second);
      if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
    }
    // The fan of the first corner keeps the vertex; each other fan gets a copy.
    fan_vertex.assign(n, kNoNewVertex);
    for (std::uint32_t k = 0; k < n; ++k) {
      const std::uint32_t root = find_root(parent, k);
      if (root == 0) continue;
      if (fan_vertex[root] == kNoNewVertex) {
        fan_vertex[root] = static_cast<std::uint32_t>(vertices.size());
        const Vec3 at = vertices[vertex];
        vertices.push_back(at);
        copy_of.push_back(vertex);
      }
      renames.emplace_back(corners[b + k].second, fan_vertex[root]);
    }
    b = e;
  }
  for (const auto& [corner, v] : renames) triangles[corner / 3][corner % 3] = v;
  return copy_of;
}

}  // namespace rolypoly::mesh
