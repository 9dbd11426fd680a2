#pragma once
// Whether the model stands on its own the way --up turns it (README "Designing a toy"): a figure on
// its nose or its side usually would tip over on its own, its centre of mass outside what it stands
// on. U is glued on L, so this does not stop a design; it points at a wrong --up.

#include <optional>

#include "core/result.h"
#include "design/orientation.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::design {

struct Standing {
  // How far the centre of mass lies inside the convex hull of the footprint (the section
  // at the default cut), horizontally; negative: outside, the model would tip over.
  double depth_mm = 0.0;
  double center_height_mm = 0.0;  // of the centre of mass above the lowest point
  // depth over height: the tangent of the tilt it stands up to (negative: it tips).
  double steadiness() const { return center_height_mm > 0 ? depth_mm / center_height_mm : 0; }
};

// Precondition: `oriented` is a closed solid in mm, +z up. Errors: kInvalidMesh when the
// footprint has no area.
Result<Standing> standing(const mesh::TriangleMesh& oriented);

// When the model as turned by `given` would tip over: the up axis, of the six, on which it
// stands steadiest, if that one stands. `mesh_mm` is the model in mm, as read.
std::optional<UpAxis> likely_up_axis(const mesh::TriangleMesh& mesh_mm, UpAxis given);

}  // namespace rolypoly::design
