#pragma once
// Exact-predicate geometry for validation (validate.h). CGAL's templates are instantiated
// in four translation units of mesh/ only (this one's, triangulate_polygon.cpp, hole_fill.cpp
// and shell_union.cpp): the rest of the library sees plain functions.

#include <cstdint>
#include <utility>
#include <vector>

#include "core/vec.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::mesh {

// Exactly: whether the three points lie on one line (the triangle has no area).
bool are_collinear(const Vec3& p, const Vec3& q, const Vec3& r);

// Intersecting pairs counted by the parts (shells) their two triangles belong to.
struct PartPair {
  std::uint32_t a = 0, b = 0;  // a <= b; a == b: the part intersects itself
  std::size_t pairs = 0;
};

struct SelfIntersections {
  std::size_t pairs = 0;  // intersecting triangle pairs
  // The lexicographically smallest pairs (first < second), at most kKeptPairs of them.
  static constexpr std::size_t kKeptPairs = 8;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> first_pairs;
  // When part labels were given: every pair of parts that intersect, ascending by (a, b).
  std::vector<PartPair> part_pairs;
};

// Where candidate pairs (triangles whose boxes overlap) come from: kAuto uses a uniform
// grid when the triangles are of similar size and CGAL's box_self_intersection_d sweep
// otherwise; kSweep always sweeps (tests compare the two).
enum class CandidateSearch { kAuto, kSweep };

// Pairs of triangles that intersect other than where they are adjacent: triangles that
// share a vertex may only meet there, triangles that share an edge only along it (so two
// that fold onto each other across their edge, coplanar, intersect). Exact predicates
// (CGAL's Epick kernel); vertices whose fan provably cannot intersect itself skip the
// tests of their adjacent pairs.
// With `part_of` (a label per triangle), the pairs are also counted by part (part_pairs).
// Precondition: no triangle is degenerate (repeated index or collinear corners).
SelfIntersections find_self_intersections(const std::vector<Vec3>& vertices,
                                          const std::vector<Triangle>& triangles,
                                          CandidateSearch search = CandidateSearch::kAuto,
                                          const std::vector<std::uint32_t>* part_of = nullptr);

}  // namespace rolypoly::mesh
