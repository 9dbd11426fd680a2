#pragma once
// Validation and repair of a triangle soup into a closed solid: every mesh a slicer prints.
//
// Safe repairs only change how the surface is described, never its shape: welding
// vertices at the same position, dropping triangles without area, dropping coincident
// copies of a triangle, splitting non-manifold vertices (one vertex per fan of triangles),
// reorienting triangles so that every shell is consistently oriented and encloses positive
// volume. Two repairs change the shape the way a slicer does: small holes (under the bounds
// of ValidationOptions) are closed by patches on their own boundary, and closed shells that
// overlap are replaced by their union (the slicer prints the union of each layer's outlines).
// What has no inside (open surfaces with larger holes, flat sheets), non-manifold edges,
// non-orientable parts and shells that intersect themselves are reported, with what the user
// can do, and make `is_solid` false.
//
// Safe for untrusted input: any soup (empty, NaN or infinite coordinates, out-of-range
// indices, more than 1,431,655,765 triangles) gives a report, never undefined behaviour.

#include <cstddef>
#include <string>
#include <vector>

#include "core/progress.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::mesh {

enum class DefectKind {
  kNonFinite,                // triangles with a NaN/infinite coordinate or an out-of-range index
  kDuplicateVertices,        // vertices at the same position (within the weld tolerance)
  kDegenerateTriangle,       // repeated vertex or exactly collinear corners: no area
  kDuplicateTriangle,        // a triangle on the same three vertices as an earlier one
  kOpenBoundary,             // edges with one triangle: holes (small ones are filled)
  kNonManifoldEdge,          // edges with more than two triangles
  kNonManifoldVertex,        // vertices whose triangles form several fans (bow-tie): split
  kInconsistentOrientation,  // neighbours that traverse their shared edge the same way
  kInverted,                 // shells oriented inward (negative volume where positive is due)
  kSelfIntersection,         // pairs of non-adjacent triangles that intersect (between closed
                             // shells: joined by their union)
  kSeveralShells,            // more than one connected shell (allowed in a solid)
};

// Short lower-case name: "open boundary", "non-manifold edge", ...
const char* to_string(DefectKind kind);

struct Defect {
  DefectKind kind = DefectKind::kNonFinite;
  // What is counted depends on the kind: triangles (non-finite, degenerate, duplicate,
  // reoriented), vertices (duplicate, non-manifold), edges (boundary, non-manifold),
  // shells (inverted, several), triangle pairs (self-intersection).
  std::size_t count = 0;
  // The first few places, as input triangle indices or positions in mm:
  // "triangles 12, 40, 77 and 9 more", "edge (1.20, 3.40, 0.00)-(1.20, 3.90, 0.00)".
  std::string where;
  bool repaired = false;  // made safe by a repair listed in ValidationReport::repairs
};

struct ValidationReport {
  std::size_t input_triangles = 0;
  std::size_t output_triangles = 0;
  std::size_t output_vertices = 0;
  std::size_t shells = 0;  // shells of the output: triangles joined through shared edges
  // Every defect found, counted on the input after welding (as the test meshes' MANIFEST
  // counts them): edges and shells before the triangle repairs, self-intersections after
  // them plus the coincident pairs that removing duplicates repaired, orientation on what
  // is left. A kind whose places are only partly repaired appears twice: the repaired
  // part and the rest. kSeveralShells is information, not a fault: it counts the input's
  // shells (triangles with a repeated index belong to none) and is marked repaired when
  // the repairs leave one shell.
  std::vector<Defect> defects;
  // What was done, in order: "welded 17568 duplicate vertices", "removed 2 degenerate
  // triangles", "split 1 non-manifold vertex at (…) mm", "filled a hole of 23 edges at (…) mm,
  // … mm across …, adding … mm² of surface", "reoriented 120 triangles", "flipped 1 inverted
  // shell", "2 overlapping shells joined into one solid; union volume … mm³, overlap … mm³".
  std::vector<std::string> repairs;
  // Closed, edge-manifold and vertex-manifold, consistently oriented with outward normals
  // (a shell nested inside another points inward), no self-intersections, not empty.
  // Several disjoint shells are allowed.
  bool is_solid = false;
  // When !is_solid: why, in one sentence, with what the user can do.
  std::string reason;

  // The defects of one kind, repaired or not, summed (0 when absent).
  std::size_t count(DefectKind kind) const;
  // Whether any place of this kind is left unrepaired.
  bool has_unrepaired(DefectKind kind) const;
};

struct ValidationOptions {
  // Vertices closer than this are merged; 0 merges only identical positions (-0 == +0).
  double weld_tolerance_mm = 0.0;
  // Exact-predicate test of every pair of triangles whose boxes overlap (the slow part);
  // when false, self-intersections are neither reported nor held against `is_solid` (nor
  // are overlapping shells joined).
  bool check_self_intersections = true;
  // A hole (a loop of boundary edges) is filled when the diagonal of its loop's box is at
  // most this share of the diagonal of the model's box, and its patch at most
  // `max_hole_area_share` of the area of the shell around it (so that a stray sheet is not
  // closed into a flat nothing); 0 fills none.
  double max_hole_extent_share = 0.1;
  double max_hole_area_share = 0.25;
};

struct ValidatedMesh {
  TriangleMesh mesh;  // the repaired mesh: welded, only referenced vertices, outward
  ValidationReport report;
};

// Welds vertices, drops degenerate (repeated index, zero area) and duplicate triangles,
// splits non-manifold vertices, fills small holes (CGAL's triangulate_hole_polyline),
// makes orientation consistent per shell (BFS over manifold edges), flips closed shells
// that are inverted (decided by nesting: a shell inside an odd number of closed shells
// points inward; open shells are left as they are; a shell that crosses another is a solid
// of its own), replaces closed shells that intersect one another by their union (CGAL's
// corefinement), and detects open boundary, non-manifold edges, self-intersections (exact
// predicates) and several shells. Progress stage: "validating".
// Cost: linear in the number of triangles for meshes of similar-sized triangles (hashing,
// counting sorts, a uniform grid for self-intersection candidates), about 0.5 s for 576k
// triangles; uneven meshes fall back to CGAL's O(n log³ n + pairs) box sweep.
ValidatedMesh validate_and_repair(TriangleMesh soup, const ValidationOptions& options = {},
                                  const ProgressFn& progress = {});

}  // namespace rolypoly::mesh
