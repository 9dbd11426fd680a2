#pragma once
// Cutting a closed solid by a horizontal plane and capping the cut: how U gets the flat
// bottom it is glued to the base with (docs/design.md, "Parts and frame").

#include <vector>

#include "core/result.h"
#include "mesh/triangle_mesh.h"
#include "mesh/triangulate_polygon.h"

namespace rolypoly::mesh {

struct PlaneCut {
  TriangleMesh upper;             // the part above the plane, closed by a cap facing −z
  std::vector<PlanarLoop> loops;  // the section outlines at the plane (ids into upper.vertices)
  double z_mm = 0.0;              // the plane actually used (nudged off vertices)
  double cap_area_mm2 = 0.0;
  Vec2 cap_centroid_mm = Vec2::Zero();
};

// Keeps the part of `solid` above z = z_mm. `cap_holes` are extra loops (for example the
// alignment socket's opening) cut out of the cap; each must lie inside the section.
// Preconditions: `solid` is closed and consistently oriented.
// Fails with kInvalidMesh when the plane misses the solid or the section is not closed.
Result<PlaneCut> cut_below(const TriangleMesh& solid, double z_mm,
                           const std::vector<std::vector<Vec2>>& cap_holes = {});

// The section of a closed solid at height z (no cut made): its outlines as 2D loops.
Result<std::vector<std::vector<Vec2>>> plane_section(const TriangleMesh& solid, double z_mm);

}  // namespace rolypoly::mesh
