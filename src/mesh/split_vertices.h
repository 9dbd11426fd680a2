#pragma once
// Splitting non-manifold vertices for validation (validate.h): a vertex whose triangles form
// several fans (edge-connected around it; two solids touching at a point, a surface that
// touches itself) becomes one vertex per fan, at the same position. Only the indices change:
// every edge keeps its triangles, so the shape and the edge topology stay as they were.

#include <cstdint>
#include <vector>

#include "core/vec.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::mesh {

// Gives each fan of the listed vertices but the one holding the vertex's first corner a new
// vertex, appended to `vertices`, and renames the fan's corners to it. Returns, per vertex
// appended, the vertex it copies. Precondition: `nonmanifold` holds distinct indices of
// `vertices`, and no triangle of `triangles` repeats an index.
std::vector<std::uint32_t> split_fans(std::vector<Vec3>& vertices, std::vector<Triangle>& triangles,
                                      const std::vector<std::uint32_t>& nonmanifold);

}  // namespace rolypoly::mesh
