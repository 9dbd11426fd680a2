#pragma once
// Shells and orientation for validation (validate.h): consistent orientation by BFS over
// manifold edges, then each shell turned to enclose its volume the right way round.

#include <cstdint>
#include <vector>

#include "core/vec.h"
#include "mesh/triangle_mesh.h"
#include "topology.h"

namespace rolypoly::mesh {

struct Shells {
  std::vector<std::uint32_t> shell_of;  // per triangle
  std::vector<std::uint32_t> size;      // triangles per shell
  std::vector<std::uint8_t> closed;     // per shell: no boundary nor non-manifold edge
  std::size_t count() const { return size.size(); }
};

struct OrientationResult {
  Shells shells;                                  // components over manifold edges
  std::vector<std::uint32_t> reoriented;          // triangles turned to agree with their shell
  std::size_t conflicting_edges = 0;              // still inconsistent: the shell is not orientable
  std::vector<std::uint32_t> conflict_triangles;  // one triangle per conflicting edge
  std::vector<std::uint32_t> inverted;            // shells turned over as a whole
  std::vector<std::uint32_t> nesting_depth;       // per shell: closed shells around it
};

// Reorients `triangles` in place: within each shell the minority agrees with the majority
// (ties keep the lowest-index triangle), then a closed shell whose signed volume has the
// wrong sign for its nesting depth (even: outward, odd: inward) is turned over. Only
// closed shells count as containers. A shell holding a triangle flagged in `crossing` (one
// flag a triangle, or empty) intersects another shell: its nesting is not defined, and it is
// taken as a solid of its own (depth 0, outward), as the slicer's union of overlapping shells
// takes it. Precondition: `topo` describes `triangles`.
OrientationResult orient_shells(const std::vector<Vec3>& vertices, std::vector<Triangle>& triangles,
                                const MeshTopology& topo,
                                const std::vector<std::uint8_t>& crossing = {});

}  // namespace rolypoly::mesh
