#pragma once
// Flat spots (docs/design.md, "What the physics says about margins"): a tessellated base is a
// polygon in every meridian, and a base printed dome up in layers of height t is a staircase
// whose top is a flat of radius √(t/a). The toy rests on any flat that the vertical through
// its centre of mass meets, so it can stall short of upright by up to about
// (facet angle) × R / (2|R − c_M|), R = 1/(2a). Here the meridian polygons are checked flat
// by flat (exactly, for a centre of mass on the axis), and the estimate is given beside.

#include <vector>

#include "design/base_mesh.h"
#include "design/base_shape.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::analysis {

// A meridian polygon of the base: corners (radius ρ, height z) from the axis outward, the
// first at ρ = 0 (or the inner edge of a flat at the bottom, then starting at (0, z0)).
using MeridianPolygon = std::vector<Vec2>;

// Largest tilt (degrees) of a flat on which a toy with its centre of mass on the axis at
// cm_height_mm rests; 0 when it rests on none but the bottom one (upright).
double stall_tilt_deg(const MeridianPolygon& corners, double cm_height_mm);

// The meridian of base_mesh(shape, …, tessellation): the rings' radii.
MeridianPolygon tessellated_meridian(const design::BaseShape& shape,
                                     const design::BaseTessellation& tessellation);

// The printed staircase's convex outline: layer k (k = 1, 2, …, toy frame z from (k−1)t to
// kt) has the radius √(kt/a), so the tip is a flat of radius √(t/a).
MeridianPolygon layered_meridian(const design::BaseShape& shape, double layer_height_mm);

// Largest angle (degrees) between the normals of neighbouring dome facets of a base mesh,
// among facets within `within_deg` of level (where the toy comes to rest).
double max_facet_angle_deg(const mesh::TriangleMesh& base_toy, const design::BaseShape& shape,
                           double within_deg = 3.0);

struct FlatSpots {
  double facet_angle_deg = 0.0;           // of the base mesh near its vertex
  double facet_stall_estimate_deg = 0.0;  // facet angle × R / (2|R − c_M|)
  double facet_stall_deg = 0.0;           // exact, on the tessellated meridian
  double layer_height_mm = 0.0;
  double layer_flat_radius_mm = 0.0;   // √(t/a)
  double layer_facet_angle_deg = 0.0;  // between the tip flat and the first terrace chord
  double layer_stall_estimate_deg = 0.0;
  double layer_stall_deg = 0.0;  // exact, on the staircase outline
  double limit_deg = 1.0;
  // The largest 2a·c_M at which the printed staircase stalls under the limit (0 if none).
  double layer_margin_needed = 0.0;
  // A tessellation whose facets stall under the limit (the design's, when it already does).
  design::BaseTessellation tessellation;
  bool facets_ok = true;
  bool layers_ok = true;
};

// Precondition: shape valid, layer_height_mm > 0, limit_deg > 0.
FlatSpots analyse_flat_spots(const mesh::TriangleMesh& base_toy, const design::BaseShape& shape,
                             const design::BaseTessellation& used, double cm_height_mm,
                             double layer_height_mm, double limit_deg = 1.0);

}  // namespace rolypoly::analysis
