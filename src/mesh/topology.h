#pragma once
// Edge and vertex topology of an indexed triangle mesh for validation (validate.h), from a
// vertex → triangle index (counting sort) rather than a halfedge data structure.

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "mesh/triangle_mesh.h"

namespace rolypoly::mesh {

inline constexpr std::uint32_t kNoTriangle = std::numeric_limits<std::uint32_t>::max();

// Edge `edge` of a triangle runs from corner `edge` to corner (edge + 1) % 3.
struct EdgeRef {
  std::uint32_t triangle = 0;
  std::uint8_t edge = 0;
};

struct MeshTopology {
  // Per triangle and edge: the other triangle when the edge has exactly two, else kNoTriangle.
  std::vector<std::array<std::uint32_t, 3>> neighbor;
  // Per triangle, bit `edge` set when that neighbour runs along the edge the same way
  // (the two are inconsistently oriented).
  std::vector<std::uint8_t> same_direction;
  std::vector<EdgeRef> boundary_edges;     // edges with one triangle
  std::vector<EdgeRef> nonmanifold_edges;  // edges with three or more, one reference each
  std::vector<std::uint32_t> nonmanifold_edge_triangles;  // every triangle on such an edge
  std::size_t inconsistent_edges = 0;  // manifold edges run the same way by both triangles
  std::vector<std::uint32_t> nonmanifold_vertices;  // several fans meet there
  // Parts: triangles joined through shared edges, manifold or not, numbered in order of
  // their first triangle; kNoTriangle for triangles left out of parts.
  std::vector<std::uint32_t> part_of;
  std::size_t parts = 0;
};

// Precondition: indices < vertex_count. A triangle with a repeated index has no edges: it
// counts for nothing and belongs to no part, so that a soup can be analysed before repair.
MeshTopology analyse_topology(std::size_t vertex_count, const std::vector<Triangle>& triangles);

}  // namespace rolypoly::mesh
