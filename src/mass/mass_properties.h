#pragma once
// Exact volume, centroid and inertia of a closed, outward-oriented triangle mesh by the
// divergence theorem: a signed tetrahedron from a local origin to each triangle.

#include "mass/moments.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::mass {

// Moments of the solid bounded by `mesh`, about the frame's origin. Computed relative to
// a local origin inside the bounding box and with compensated block sums, so large
// coordinates do not cost precision. Precondition: indices are in range.
Moments solid_moments(const mesh::TriangleMesh& mesh);

struct MassProperties {
  double volume_mm3 = 0.0;
  double mass_g = 0.0;
  Vec3 center_of_mass_mm = Vec3::Zero();
  Mat3 inertia_g_mm2 = Mat3::Zero();  // about the centre of mass
};

// Mass properties of moments weighted by volume (mm³): density in g/cm³.
MassProperties mass_properties(const Moments& volume_moments, double density_g_cm3);

// Mass properties of moments already weighted by mass (g).
MassProperties mass_properties_of_mass(const Moments& mass_moments);

}  // namespace rolypoly::mass
