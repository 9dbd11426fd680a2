#include "clean_triangles.h"

#include "hash_mix.h"

#include <algorithm>

#include "mesh/self_intersections.h"

namespace rolypoly::mesh {
namespace {

constexpr std::uint32_t kNoGroup = 0xffffffffu;
constexpr std::size_t kFirstPairs = 8;

using detail::mix;

Triangle sorted(Triangle t) {
  if (t[0] > t[1]) std::swap(t[0], t[1]);
  if (t[1] > t[2]) std::swap(t[1], t[2]);
  if (t[0] > t[1]) std::swap(t[0], t[1]);
  return t;
}

// Whether b runs around its vertices the same way as a (they hold the same vertex set).
bool same_winding(const Triangle& a, const Triangle& b) {
  for (int r = 0; r < 3; ++r)
    if (a[0] == b[r] && a[1] == b[(r + 1) % 3]) return true;
  return false;
}

struct Group {
  std::uint32_t first;   // the first triangle on these vertices
  std::int32_t net = 0;  // copies winding like `first` minus copies winding the other way
  std::uint32_t size = 0;
  bool kept = false;
};

}  // namespace

CleanedTriangles clean_triangles(const std::vector<Vec3>& vertices,
                                 const std::vector<Triangle>& triangles,
                                 const std::vector<std::uint8_t>& use) {
  CleanedTriangles out;
  const std::size_t n = triangles.size();
  out.keep.assign(n, 0);

  // Open addressing from a triangle's sorted vertices to its group.
  std::size_t slots = 16;
  while (slots < 2 * n) slots *= 2;
  std::vector<std::uint32_t> table(slots, kNoGroup);
  std::vector<Group> groups;
  std::vector<std::uint32_t> group_of(n, kNoGroup);
  for (std::uint32_t t = 0; t < n; ++t) {
    if (!use[t]) continue;
    const Triangle& tri = triangles[t];
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] ||
        are_collinear(vertices[tri[0]], vertices[tri[1]], vertices[tri[2]])) {
      out.degenerate.push_back(t);
      continue;
    }
    const Triangle key = sorted(tri);
    std::size_t i = mix((std::uint64_t{key[0]} << 32 | key[1]) ^ mix(key[2])) & (slots - 1);
    for (;; i = (i + 1) & (slots - 1)) {
      if (table[i] == kNoGroup) {
        table[i] = static_cast<std::uint32_t>(groups.size());
        groups.push_back(Group{t});
        break;
      }
      if (sorted(triangles[groups[table[i]].first]) == key) break;
    }
    Group& g = groups[table[i]];
    group_of[t] = table[i];
    if (g.size > 0) {
      out.duplicate.push_back(t);
      out.coincident_pairs += g.size;
      if (out.first_coincident.size() < kFirstPairs) out.first_coincident.emplace_back(g.first, t);
    }
    ++g.size;
    g.net += same_winding(triangles[g.first], tri) ? 1 : -1;
  }

  for (std::uint32_t t = 0; t < n; ++t) {
    if (group_of[t] == kNoGroup) continue;
    Group& g = groups[group_of[t]];
    const bool along = same_winding(triangles[g.first], triangles[t]);
    if (!g.kept && g.net != 0 && along == (g.net > 0)) {
      g.kept = true;
      out.keep[t] = 1;
    } else {
      ++out.removed_duplicates;
    }
  }
  return out;
}

}  // namespace rolypoly::mesh
