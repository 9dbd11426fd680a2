#pragma once
// The union of overlapping closed shells for validation (validate.h): what a slicer prints
// where shells overlap (it fills the union of each layer's outlines), as one closed surface,
// by CGAL's corefinement (Polygon_mesh_processing::corefine_and_compute_union: exact
// predicates, the new vertices rounded to double).

#include <string>
#include <vector>

#include "core/vec.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::mesh {

struct ShellUnion {
  bool joined = false;
  std::string failure;  // when not joined: why, after "the shells ...": "have a union that ..."
  std::vector<Vec3> vertices;
  std::vector<Triangle> triangles;  // outward
};

// Preconditions: each shell indexes `vertices`, is closed, edge- and vertex-manifold,
// outward, free of degenerate triangles and does not intersect itself; the shells may
// intersect each other. A shell with two vertices at one position is refused (CGAL would
// take it as intersecting itself).
ShellUnion union_of_shells(const std::vector<Vec3>& vertices,
                           const std::vector<std::vector<Triangle>>& shells);

}  // namespace rolypoly::mesh
