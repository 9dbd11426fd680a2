#pragma once
// Filling small holes for validation (validate.h): the boundary loops of an edge- and
// vertex-manifold part are traced, and each loop small enough, against the model and against
// its own shell, is closed by a patch of triangles on its own vertices (CGAL's
// triangulate_hole_polyline: the minimum-weight triangulation by dihedral angle and area,
// Liepa, "Filling holes in meshes", SGP 2003). Larger holes are left open and listed.

#include <cstdint>
#include <vector>

#include "core/vec.h"
#include "mesh/triangle_mesh.h"
#include "topology.h"

namespace rolypoly::mesh {

struct HoleBounds {
  double extent_share = 0.1;  // of the model's box diagonal: the loop's box diagonal at most
  double area_share = 0.25;   // of the area of the shell around the hole: the patch at most
};

enum class HoleOutcome {
  kFilled,
  kTooLarge,           // the loop spans more than extent_share of the model
  kTooMuchOfItsShell,  // the patch would be more than area_share of its shell: no inside
  kNotFillable,        // no triangulation that keeps the surface manifold
};

struct Hole {
  std::vector<std::uint32_t> loop;  // vertices, each boundary edge run against its triangle
  double perimeter_mm = 0.0;
  double extent_mm = 0.0;  // the diagonal of the loop's box
  Vec3 centre{0, 0, 0};    // the loop's mean vertex
  double area_mm2 = 0.0;   // the patch's area (0 when none was made)
  HoleOutcome outcome = HoleOutcome::kTooLarge;
};

struct HoleFilling {
  double model_diagonal_mm = 0.0;
  std::vector<Hole> holes;        // every traced loop, largest extent first
  std::vector<Triangle> patches;  // triangles of the filled holes, oriented with the surface
};

// The holes of the parts (topo.part_of) without non-manifold edges; a boundary edge of a
// part with one is left as it is. Patches whose edges the surface already has elsewhere are
// not made (kNotFillable). Precondition: `topo` describes `triangles`, which have no
// non-manifold vertex (split_vertices.h) and no degenerate triangle.
HoleFilling fill_small_holes(const std::vector<Vec3>& vertices,
                             const std::vector<Triangle>& triangles, const MeshTopology& topo,
                             const HoleBounds& bounds);

}  // namespace rolypoly::mesh
