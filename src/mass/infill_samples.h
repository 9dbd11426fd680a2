#pragma once
// Where a slicer would lay sparse infill: the solid minus its shell (perimeters and top
// and bottom skins), sampled on a lattice of small cubes. The lattice depends only on the
// solid, its anchor and the spacing, never on the region grid, so region grids of any
// cell size (a multiple of the spacing, anchored alike) bin the same samples.

#include <vector>

#include "core/progress.h"
#include "mass/grid.h"
#include "mass/moments.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::mass {

struct ShellThickness {
  double wall_mm = 0.9;    // perimeters × line width, measured across the surface
  double top_mm = 1.0;     // top skin layers × layer height, measured vertically
  double bottom_mm = 0.8;  // bottom skin layers × layer height, measured vertically
};

struct InfillSamples {
  double spacing_mm = 0.0;
  std::vector<Vec3> centers;  // cube centres; each cube is spacing_mm on a side

  double volume_mm3() const { return centers.size() * spacing_mm * spacing_mm * spacing_mm; }
};

// A lattice point is infill when it is inside the solid, at least top/bottom away from
// the surface vertically, and at least `wall` away from it in any direction (the 3D
// distance is a conservative stand-in for the slicer's horizontal perimeter offset).
// Precondition: spacing ≤ wall (so that every sample cube lies inside the solid).
InfillSamples sample_infill(const mesh::TriangleMesh& solid, const Vec3& anchor, double spacing_mm,
                            const ShellThickness& shell, const ProgressFn& progress = {});

// Exact moments (with second moments) of the sample cubes in each cell. Precondition:
// grid.cell_mm is a whole multiple of the spacing and the grid is anchored on the lattice.
std::vector<Moments> bin_samples(const InfillSamples& samples, const Grid& grid);

// Moments of one sample cube centred at c.
Moments cube_moments(const Vec3& c, double side_mm);

}  // namespace rolypoly::mass
