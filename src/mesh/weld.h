#pragma once
// Vertex welding for validation (validate.h): merges soup vertices at the same position,
// or within a tolerance, by hashing positions; no sorting, no halfedge structure.

#include <cstdint>
#include <limits>
#include <vector>

#include "core/vec.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::mesh {

inline constexpr std::uint32_t kNoVertex = std::numeric_limits<std::uint32_t>::max();

struct WeldResult {
  std::vector<Vec3> vertices;          // welded positions, in order of first use
  std::vector<std::uint32_t> remap;    // soup vertex → welded vertex; kNoVertex when unused
  std::size_t used_soup_vertices = 0;  // distinct soup vertices referenced by a used triangle
  std::size_t merged() const { return used_soup_vertices - vertices.size(); }
};

// Welds the vertices referenced by the triangles with use[t] != 0. Precondition: those
// triangles' indices are in range and their vertices finite. tolerance_mm = 0 merges
// identical positions only (-0 and +0 are the same); otherwise a vertex joins the nearest
// earlier welded vertex within the tolerance, so the result depends on the order of use.
WeldResult weld_vertices(const std::vector<Vec3>& vertices, const std::vector<Triangle>& triangles,
                         const std::vector<std::uint8_t>& use, double tolerance_mm);

}  // namespace rolypoly::mesh
