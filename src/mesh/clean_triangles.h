#pragma once
// Dropping triangles that add nothing to a solid, for validation (validate.h): degenerate
// ones (no area) and coincident copies (the same three vertices).

#include <cstdint>
#include <utility>
#include <vector>

#include "core/vec.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::mesh {

struct CleanedTriangles {
  std::vector<std::uint8_t> keep;         // per triangle
  std::vector<std::uint32_t> degenerate;  // repeated index or exactly collinear corners
  std::vector<std::uint32_t> duplicate;   // on the same vertices as an earlier triangle
  std::size_t removed_duplicates = 0;     // copies dropped (can exceed duplicate.size())
  // Pairs of coincident triangles (k copies make k(k-1)/2), and the first few of them.
  std::size_t coincident_pairs = 0;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> first_coincident;
};

// Triangles with use[t] == 0 are skipped (and not kept). Copies of one triangle cancel by
// orientation: k copies one way and m the other way leave one copy of the majority way, or
// none when k == m (a back-to-back pair encloses nothing; an internal wall shared by two
// closed parts disappears, joining them). Precondition: indices of used triangles are in range.
CleanedTriangles clean_triangles(const std::vector<Vec3>& vertices,
                                 const std::vector<Triangle>& triangles,
                                 const std::vector<std::uint8_t>& use);

}  // namespace rolypoly::mesh
