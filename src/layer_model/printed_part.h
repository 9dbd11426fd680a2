#pragma once
// The slicer's own picture of a part (docs/layer_model.md): the part cut into the print's
// layers, each layer's outline, and in it where the slicer lays sparse infill once its
// perimeters, top and bottom skins and vertical shells are taken out, by the rules of the
// slicer that will print it. Everything else in the outline is printed solid.

#include <string_view>
#include <vector>

#include "core/progress.h"
#include "core/vec.h"
#include "mass/grid.h"
#include "mass/moments.h"
#include "mesh/triangle_mesh.h"
#include "print_model/profiles.h"

namespace rolypoly::layer_model {

// Whose rules make the shell: PrusaSlicer's (perimeters, "ensure vertical shell thickness")
// or CuraEngine's (walls, skins from the layers above and below).
enum class ShellRules { kPrusaSlicer, kCuraEngine };

// The rules of the slicer a density profile was measured with (its "slicer" field);
// PrusaSlicer's for any other.
ShellRules rules_for_slicer(std::string_view slicer);

// Closed loops, counter-clockwise around material and clockwise around holes.
using Loops = std::vector<std::vector<Vec2>>;

struct PrintedLayer {
  double bottom_mm = 0.0, top_mm = 0.0;  // the layer's extent in z
  double slice_mm = 0.0;                 // where the slicer cuts the mesh: its middle
  Loops outline;                         // the material of the layer
  Loops sparse;                          // where sparse infill goes
  Loops sparse_edge;                     // a band kSparseEdgeBandMm wide inside its boundary
  Loops doubled;                         // where the infill overlaps the perimeters
  Loops bridged;                         // where bridges lay more than the layer height
  double bridge_excess_mm = 0.0;         // how much more, per mm² of bridge
};

struct PrintedPart {
  ShellRules rules = ShellRules::kPrusaSlicer;
  std::vector<PrintedLayer> layers;  // from the bed up
};

// How far in from a layer's outline the slicer's infill area starts, with the print's
// perimeters at layer height h: PrusaSlicer's fill area (perimeters, less the infill
// overlap), CuraEngine's inside of its walls (wall_line_count line widths).
double fill_inset_mm(ShellRules rules, const print_model::PrintProfile& print, double height_mm);

// The part as printed standing on z = 0 (its lowest point there), with the print profile's
// first layer height, layer height, line width, perimeters and top and bottom layers.
PrintedPart print_part(const mesh::TriangleMesh& part, const print_model::PrintProfile& print,
                       ShellRules rules, const ProgressFn& progress = {});

// Moments of the printed layers as solid prisms.
mass::Moments solid_moments(const PrintedPart& part);
// Moments of the material laid twice where the infill overlaps the perimeters (solid there:
// the sparse infill's share of it is in its measured density).
mass::Moments doubled_moments(const PrintedPart& part);
// Moments of what bridges lay beyond the layer height.
mass::Moments bridge_moments(const PrintedPart& part);
// Moments of the sparse-infill volume in each cell of the grid. A layer belongs to the cell
// its slice height is in, as the slicer assigns it to the modifier volume cut there.
std::vector<mass::Moments> sparse_moments(const PrintedPart& part, const mass::Grid& grid);
// Per cell, the sparse area's boundary length times the layer height (mm²), as moments: where
// the slicer anchors and joins its infill lines along the perimeters and skins, which a
// calibration cube has in its own proportion to its area (docs/layer_model.md). Measured from
// a band kSparseEdgeBandMm wide inside the boundary; the walls between cells are no boundary.
std::vector<mass::Moments> sparse_edge_moments(const PrintedPart& part, const mass::Grid& grid);
inline constexpr double kSparseEdgeBandMm = 0.05;
// The whole sparse-infill volume.
mass::Moments sparse_total(const PrintedPart& part);

}  // namespace rolypoly::layer_model
