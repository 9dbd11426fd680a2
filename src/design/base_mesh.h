#pragma once
// The base L as a printable mesh: the paraboloid z = a(x² + y²) up to its rim at h = a r²,
// closed by its flat top, with the alignment peg standing on the top, and optionally a
// cavity for a weight (weight_pocket.h) inside it.

#include <optional>

#include "core/result.h"
#include "design/base_shape.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::design {

struct PegOnBase {
  Vec2 center_mm = Vec2::Zero();  // in the toy frame
  double radius_mm = 0.0;
  double height_mm = 0.0;
};

// A closed cylindrical void on the axis, toy frame. It becomes a second shell of the mesh,
// facing inward, so the mesh stays one valid closed solid (with a hole) and the slicers
// print around the void.
struct CavityInBase {
  double radius_mm = 0.0;
  double z0_mm = 0.0;  // floor
  double z1_mm = 0.0;  // roof
  int segments = 180;
};

struct BaseTessellation {
  // Rings are spaced evenly in slope angle so that no facet tilts more than
  // max_facet_angle_deg from its neighbour: facets are flat spots the toy can stall on.
  double max_facet_angle_deg = 0.25;
  int slices = 360;
};

// Precondition: shape.a_per_mm > 0, shape.radius_mm > 0; the peg, if any, inside the rim; the
// cavity, if any, strictly inside L (weight_pocket.h places it with a wall).
Result<mesh::TriangleMesh> base_mesh(const BaseShape& shape, const std::optional<PegOnBase>& peg,
                                     const BaseTessellation& tessellation = {},
                                     const std::optional<CavityInBase>& cavity = std::nullopt);

}  // namespace rolypoly::design
