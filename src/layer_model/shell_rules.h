#pragma once
// Where each slicer lays sparse infill in a stack of layer outlines (docs/layer_model.md):
// the outline less its perimeters, less the top and bottom skins and vertical shells the
// layers above and below call for.

#include <vector>

#include "clipper_paths.h"
#include "printed_part.h"

namespace rolypoly::layer_model {

struct LayerShape {
  double height_mm = 0.0;
  ClipperLib::Paths outline;
  ClipperLib::Paths fill;  // inside the perimeters (fill_inset_mm), set by with_fill_areas
};

// The layers with their fill areas, by the slicer's rules: what every rule below starts from.
std::vector<LayerShape> with_fill_areas(std::vector<LayerShape> layers,
                                        const print_model::PrintProfile& print, ShellRules rules);

// One sparse area per layer of `layers` (bottom first).
std::vector<ClipperLib::Paths> sparse_areas(const std::vector<LayerShape>& layers,
                                            const print_model::PrintProfile& print,
                                            ShellRules rules);

// Per layer, the band where the slicer lays material twice: PrusaSlicer's infill reaches a
// quarter spacing into the inner perimeter, whose bead covers it already (3s/4 − w/2 wide,
// 0.08 mm with 0.45 mm lines at 0.2 mm). CuraEngine lays its walls edge to edge: none.
std::vector<ClipperLib::Paths> doubled_bands(const std::vector<LayerShape>& layers,
                                             const print_model::PrintProfile& print,
                                             ShellRules rules);

// Per layer, where PrusaSlicer lays bridges: bottom surfaces over air (i > 0) and the first
// solid layer over sparse infill (bridge_over_infill: over two layers of it, at least three
// bridge lines wide). Its thick bridges are round beads of the nozzle's diameter d, spaced
// d + 0.05 mm: πd²/4 / (d + 0.05) of material per mm² where a layer lays h.
std::vector<ClipperLib::Paths> bridged_areas(const std::vector<LayerShape>& layers,
                                             const std::vector<ClipperLib::Paths>& sparse,
                                             const print_model::PrintProfile& print,
                                             ShellRules rules);
// What a bridge lays beyond a layer of height h, per mm² (0.40 for a 0.4 mm nozzle at 0.2 mm).
double bridge_excess_mm(const print_model::PrintProfile& print, double height_mm);

// The spacing of neighbouring lines of width w at layer height h, as PrusaSlicer's Flow
// computes it: a rectangle with semicircular ends, w − h(1 − π/4).
double line_spacing_mm(double width_mm, double height_mm);

}  // namespace rolypoly::layer_model
