#pragma once
// A mesh cut by horizontal planes into each plane's closed outlines, the way a slicer
// starts: the non-zero union of the loops where the surface crosses the plane, so that
// overlapping or nested shells give the solid the slicer prints, and cracks narrower than
// twice the closing radius are closed (PrusaSlicer's slice_closing_radius, 0.049 mm).

#include <vector>

#include "clipper_paths.h"
#include "core/progress.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::layer_model {

inline constexpr double kClosingRadiusMm = 0.049;
inline constexpr double kSimplifyMm = 0.0125;

// One union of outlines per height in slice_z_mm (any order). Loops that do not close
// (the mesh has a hole there) are left out.
std::vector<ClipperLib::Paths> slice_mesh(const mesh::TriangleMesh& mesh,
                                          const std::vector<double>& slice_z_mm,
                                          const ProgressFn& progress = {});

}  // namespace rolypoly::layer_model
