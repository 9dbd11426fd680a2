#pragma once
// A printed gluing jig (README "Designing a toy", assembly): when no peg sets U's place on
// L, a thin plate that lies on L's flat top, centred by a skirt around L's rim, with a
// cut-out shaped like U's bottom at U's (shifted) place. Set on L, it takes U's foot, and U
// is glued where the design put it; then it lifts off. It is not part of the toy: the mass
// model does not change. Both faces of the interface stay flat, so U and L still print on
// them without supports.

#include <vector>

#include "core/result.h"
#include "core/vec.h"
#include "design/base_shape.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::design {

struct JigOptions {
  double plate_mm = 2.4;      // thickness of the plate on L's top
  double skirt_mm = 3.0;      // how far the skirt reaches down around L's rim
  double wall_mm = 1.6;       // skirt's wall
  double clearance_mm = 0.1;  // radial, at the rim and around U's foot: the glue error's bound
};

struct GluingJig {
  mesh::TriangleMesh mesh;  // in the print orientation: plate face down at z = 0
  std::size_t cutouts = 0;  // islands of U's foot
  double outer_radius_mm = 0.0;
  // Largest sideways error of U's place it allows: the two clearances.
  double play_mm = 0.0;
};

// `upper_toy` is U in the toy frame (its cut face at z = shape.height_mm()). Errors:
// kInvalidMesh when U's foot cannot be sectioned or its outline not triangulated.
Result<GluingJig> gluing_jig(const mesh::TriangleMesh& upper_toy, const BaseShape& shape,
                             const JigOptions& options = {});

}  // namespace rolypoly::design
