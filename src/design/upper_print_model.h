#pragma once
// U as the slicer will print it (docs/layer_model.md): what it lays if all of U were solid,
// and the sparse-infill volume of each region cell. PrusaSlicer's designs use the layer
// model; CuraEngine's keep the 3D-distance shell on a lattice (docs/print-model.md), which
// matches CuraEngine 4.13's prints better than the layer model's Cura rules do so far
// (Spot at 80 mm: 0.14 mm off the axis against 0.36 mm).

#include <string>
#include <vector>

#include "core/progress.h"
#include "design/design_toy.h"
#include "mass/grid.h"
#include "mass/moments.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::design {

struct PrintedUpper {
  mass::Moments solid;                // what the slicer lays where U is all solid
  std::vector<mass::Moments> sparse;  // sparse-infill volume of each grid cell
  // Each cell's sparse boundary length × layer height (the layer model only; empty else).
  std::vector<mass::Moments> sparse_edge;
};

// "prusa-slicer layers" or "3d shell": the model print_upper uses for these settings, as
// design.json records it (settings.shell_rules).
std::string shell_model(const DesignSettings& s);

// The lattice step of the 3D-shell model for a U `height_mm` tall (cells are a whole number
// of it); the layer height for the layer model.
double shell_lattice_mm(const DesignSettings& s, double height_mm);

// U in its own frame (interface z = 0), grid in the same frame.
PrintedUpper print_upper(const mesh::TriangleMesh& upper, const DesignSettings& s,
                         const mass::Grid& grid, double lattice_mm,
                         const ProgressFn& progress = {});

}  // namespace rolypoly::design
