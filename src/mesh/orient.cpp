#include "orient.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace rolypoly::mesh {
namespace {

// Upper bound of point-in-shell triangle visits for nesting, so that a soup of many small
// shells inside one big box stays linear; beyond it shells are taken as not nested.
constexpr std::size_t kNestingBudget = 50'000'000;

void flip(Triangle& t) { std::swap(t[1], t[2]); }

struct Box {
  Vec3 min = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 max = Vec3::Constant(-std::numeric_limits<double>::infinity());
  void grow(const Vec3& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  bool contains(const Vec3& p) const {
    return (p.array() > min.array()).all() && (p.array() < max.array()).all();
  }
};

// Generalised winding number of a closed surface at q: the sum of the triangles' signed
// solid angles over 4π, by Van Oosterom and Strackee, "The solid angle of a plane
// triangle", IEEE Trans. Biomed. Eng. 30(2), 1983, eq. 8.
double winding_number(const std::vector<Vec3>& v, const std::vector<Triangle>& triangles,
                      const std::vector<std::uint32_t>& members, const Vec3& q) {
  double sum = 0.0;
  for (const std::uint32_t t : members) {
    const Vec3 a = v[triangles[t][0]] - q, b = v[triangles[t][1]] - q, c = v[triangles[t][2]] - q;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    sum += 2.0 * std::atan2(num, den);
  }
  return sum / (4.0 * std::numbers::pi);
}

}  // namespace

OrientationResult orient_shells(const std::vector<Vec3>& vertices, std::vector<Triangle>& triangles,
                                const MeshTopology& topo,
                                const std::vector<std::uint8_t>& crossing) {
  OrientationResult out;
  const std::size_t n = triangles.size();
  Shells& shells = out.shells;
  shells.shell_of.assign(n, kNoTriangle);

  // BFS over manifold edges: flip[t] says whether t must turn to agree with the seed.
  std::vector<std::uint8_t> turn(n, 0);
  std::vector<std::uint32_t> queue;
  std::vector<std::uint32_t> first_of_shell;
  for (std::uint32_t seed = 0; seed < n; ++seed) {
    if (shells.shell_of[seed] != kNoTriangle) continue;
    const auto shell = static_cast<std::uint32_t>(shells.size.size());
    shells.shell_of[seed] = shell;
    queue.assign(1, seed);
    std::size_t turned = 0;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const std::uint32_t t = queue[head];
      turned += turn[t];
      for (int e = 0; e < 3; ++e) {
        const std::uint32_t m = topo.neighbor[t][e];
        if (m == kNoTriangle) continue;
        const std::uint8_t want = turn[t] ^ ((topo.same_direction[t] >> e) & 1u);
        if (shells.shell_of[m] == kNoTriangle) {
          shells.shell_of[m] = shell;
          turn[m] = want;
          queue.push_back(m);
        } else if (turn[m] != want && t < m) {
          ++out.conflicting_edges;
          out.conflict_triangles.push_back(t);
        }
      }
    }
    // The majority sets the shell's orientation; turn the minority.
    const bool invert = 2 * turned > queue.size();
    for (const std::uint32_t t : queue) {
      if (turn[t] != invert) {
        flip(triangles[t]);
        out.reoriented.push_back(t);
      }
    }
    shells.size.push_back(static_cast<std::uint32_t>(queue.size()));
    first_of_shell.push_back(seed);
  }
  std::sort(out.reoriented.begin(), out.reoriented.end());

  const std::size_t count = shells.count();
  shells.closed.assign(count, 1);
  for (const EdgeRef& e : topo.boundary_edges) shells.closed[shells.shell_of[e.triangle]] = 0;
  for (const std::uint32_t t : topo.nonmanifold_edge_triangles)
    shells.closed[shells.shell_of[t]] = 0;

  // Volumes and winding numbers only need signs: work in coordinates relative to the
  // mesh's box, centred and scaled to [-1, 1], so that no size of model overflows them.
  Box all;
  for (const Triangle& t : triangles)
    for (const std::uint32_t v : t) all.grow(vertices[v]);
  const Vec3 origin = 0.5 * all.min + 0.5 * all.max;
  const double half = (0.5 * all.max - 0.5 * all.min).maxCoeff();
  std::vector<Vec3> unit(vertices.size(), Vec3::Zero());
  for (const Triangle& t : triangles)
    for (const std::uint32_t v : t) unit[v] = (0.5 * vertices[v] - 0.5 * origin) / (0.5 * half);

  // Signed volume of each shell about the box centre (divergence theorem).
  std::vector<Box> box(count);
  std::vector<std::vector<std::uint32_t>> members(count);
  std::vector<double> volume(count, 0.0);
  for (std::uint32_t t = 0; t < n; ++t) {
    const std::uint32_t s = shells.shell_of[t];
    members[s].push_back(t);
    const Vec3& a = unit[triangles[t][0]];
    const Vec3& b = unit[triangles[t][1]];
    const Vec3& c = unit[triangles[t][2]];
    box[s].grow(a);
    box[s].grow(b);
    box[s].grow(c);
    volume[s] += a.dot(b.cross(c)) / 6.0;
  }

  // Nesting depth: closed shells whose winding number around a point of this shell is ±1.
  out.nesting_depth.assign(count, 0);
  std::size_t budget = kNestingBudget;
  std::vector<std::uint32_t> closed_shells;
  for (std::uint32_t s = 0; s < count; ++s)
    if (shells.closed[s]) closed_shells.push_back(s);
  if (closed_shells.size() > 1) {
    for (std::uint32_t s = 0; s < count && budget > 0; ++s) {
      const Triangle& t = triangles[first_of_shell[s]];
      const Vec3 q = (unit[t[0]] + unit[t[1]] + unit[t[2]]) / 3.0;
      for (const std::uint32_t c : closed_shells) {
        if (c == s || !box[c].contains(q)) continue;
        if (members[c].size() > budget) {
          budget = 0;
          break;
        }
        budget -= members[c].size();
        if (std::abs(winding_number(unit, triangles, members[c], q)) > 0.5) ++out.nesting_depth[s];
      }
    }
  }
  if (!crossing.empty())
    for (std::uint32_t t = 0; t < n; ++t)
      if (crossing[t]) out.nesting_depth[shells.shell_of[t]] = 0;

  // Turn over closed shells whose volume has the wrong sign. An open shell has no
  // inside to point away from, and neither has a closed one without volume.
  constexpr double kNegligible = 1e-12;  // of the box's volume, 8 here
  for (std::uint32_t s = 0; s < count; ++s) {
    if (!shells.closed[s] || !(std::abs(volume[s]) > kNegligible)) continue;
    const bool want_positive = out.nesting_depth[s] % 2 == 0;
    if ((volume[s] > 0) == want_positive) continue;
    for (const std::uint32_t t : members[s]) flip(triangles[t]);
    out.inverted.push_back(s);
  }
  return out;
}

}  // namespace rolypoly::mesh
