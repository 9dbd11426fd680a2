#include "shell_rules.h"

#include <algorithm>
#include <numbers>

#include "layer_threads.h"

namespace rolypoly::layer_model {
namespace {

using Paths = ClipperLib::Paths;

Paths united(Paths a, const Paths& b) {
  a.insert(a.end(), b.begin(), b.end());
  return union_of(a);
}

// Inside the perimeters: PrusaSlicer's fill area. Its external perimeter's centre line runs
// half a line width in from the outline, each further one a spacing further in; the fill
// area starts half a spacing past the last, less the infill overlap (25 % of that half
// spacing and half the solid-infill spacing: PerimeterGenerator's infill_overlap).
double prusa_fill_inset_mm(const print_model::PrintProfile& print, double height_mm) {
  if (print.perimeters <= 0) return 0.0;
  const double w = print.line_width_mm, s = line_spacing_mm(w, height_mm);
  return 0.5 * w + (print.perimeters - 1) * s + 0.5 * s - 0.25 * s;
}

// PrusaSlicer 2.5 with "ensure vertical shell thickness" on (its default, and the toy's
// projects keep it):
// - a layer's top (bottom) surface is where the layer above (below) has no material, less
//   slivers under a tenth of a line wide (detect_surfaces_type's opening); where it reaches
//   the fill area it is grown by 3 mm into it for anchoring (process_external_surfaces'
//   margin), and is solid;
// - so is whatever of the fill area is not inside the fill area of every layer up to
//   top_layers − 1 above and bottom_layers − 1 below, or lies under (over) those layers' top
//   (bottom) surfaces grown by 1.05 solid spacings (discover_vertical_shells); that shell is
//   opened by half that and grown by 0.8 of it, so no solid strip is narrower than a line.
constexpr double kExternalInfillMarginMm = 3.0;

struct ExternalSurface {
  Paths solid;  // solid in its own layer
  Paths grown;  // what it makes solid in the layers it is projected to
};

// Where the neighbouring layer (none: the part's end) has no material under (over) this
// one, less slivers under a tenth of a line wide.
Paths exposed_surface(const Paths& outline, const Paths* neighbour,
                      const print_model::PrintProfile& print) {
  if (!neighbour) return outline;
  const double sliver = 0.1 * print.line_width_mm;
  return offset_of(offset_of(difference_of(outline, *neighbour), -sliver), sliver);
}

ExternalSurface external_surface(const Paths& outline, const Paths* neighbour, const Paths& fill,
                                 const print_model::PrintProfile& print, double height_mm) {
  const Paths surface = exposed_surface(outline, neighbour, print);
  ExternalSurface e;
  const Paths in_fill = intersection_of(surface, fill);
  if (!in_fill.empty())
    e.solid = intersection_of(offset_of(in_fill, kExternalInfillMarginMm, true), fill);
  e.grown =
      offset_of(united(surface, e.solid), 1.05 * line_spacing_mm(print.line_width_mm, height_mm));
  return e;
}

std::vector<Paths> prusa_sparse(const std::vector<LayerShape>& layers,
                                const print_model::PrintProfile& print) {
  const std::size_t n = layers.size();
  std::vector<Paths> top_grown(n), bottom_grown(n), internal(n);
  // Each layer's results from the layers' inputs, on the cores.
  for_each_layer(0, n, 16, [&](std::size_t i) {
    const double h = layers[i].height_mm;
    ExternalSurface top = external_surface(
        layers[i].outline, i + 1 < n ? &layers[i + 1].outline : nullptr, layers[i].fill, print, h);
    ExternalSurface bottom = external_surface(
        layers[i].outline, i > 0 ? &layers[i - 1].outline : nullptr, layers[i].fill, print, h);
    internal[i] = difference_of(layers[i].fill, united(top.solid, bottom.solid));
    top_grown[i] = std::move(top.grown);
    bottom_grown[i] = std::move(bottom.grown);
  });
  std::vector<Paths> sparse(n);
  const int up = std::max(0, print.top_layers - 1), down = std::max(0, print.bottom_layers - 1);
  for_each_layer(0, n, 16, [&](std::size_t i) {
    if (internal[i].empty()) return;
    Paths holes = layers[i].fill, shell;
    for (int k = 1; k <= up && i + k < n; ++k) {
      holes = intersection_of(holes, layers[i + k].fill);
      shell.insert(shell.end(), top_grown[i + k].begin(), top_grown[i + k].end());
    }
    for (int k = 1; k <= down && static_cast<int>(i) - k >= 0; ++k) {
      holes = intersection_of(holes, layers[i - k].fill);
      shell.insert(shell.end(), bottom_grown[i - k].begin(), bottom_grown[i - k].end());
    }
    shell =
        united(intersection_of(union_of(shell), internal[i]), difference_of(internal[i], holes));
    if (shell.empty()) {
      sparse[i] = internal[i];
      return;
    }
    const double s = 1.05 * line_spacing_mm(print.line_width_mm, layers[i].height_mm);
    shell = offset_of(offset_of(shell, -0.5 * s), 0.8 * s, true);
    sparse[i] = difference_of(internal[i], shell);
  });
  return sparse;
}

// CuraEngine 4.13: the walls are wall_line_count lines of the line width; skin is whatever
// of the area inside them lies outside the outline of any of the top_layers layers above or
// the bottom_layers below (SkinInfillAreaComputation: the skin overlaps the walls; none
// beyond the part's ends).
std::vector<Paths> cura_sparse(const std::vector<LayerShape>& layers,
                               const print_model::PrintProfile& print) {
  const std::size_t n = layers.size();
  std::vector<Paths> sparse(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (static_cast<int>(i) < print.bottom_layers || i + print.top_layers >= n) continue;
    Paths area = layers[i].fill;
    for (int k = 1; k <= print.top_layers && !area.empty(); ++k)
      area = intersection_of(area, layers[i + k].outline);
    for (int k = 1; k <= print.bottom_layers && !area.empty(); ++k)
      area = intersection_of(area, layers[i - k].outline);
    sparse[i] = std::move(area);
  }
  return sparse;
}

}  // namespace

std::vector<LayerShape> with_fill_areas(std::vector<LayerShape> layers,
                                        const print_model::PrintProfile& print, ShellRules rules) {
  for (LayerShape& l : layers)
    l.fill = offset_of(l.outline, -fill_inset_mm(rules, print, l.height_mm));
  return layers;
}

double fill_inset_mm(ShellRules rules, const print_model::PrintProfile& print, double height_mm) {
  return rules == ShellRules::kCuraEngine ? print.perimeters * print.line_width_mm
                                          : prusa_fill_inset_mm(print, height_mm);
}

double line_spacing_mm(double width_mm, double height_mm) {
  return width_mm - height_mm * (1.0 - 0.25 * std::numbers::pi);
}

std::vector<ClipperLib::Paths> doubled_bands(const std::vector<LayerShape>& layers,
                                             const print_model::PrintProfile& print,
                                             ShellRules rules) {
  std::vector<Paths> bands(layers.size());
  if (rules == ShellRules::kCuraEngine || print.perimeters <= 0) return bands;
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const double w = print.line_width_mm, s = line_spacing_mm(w, layers[i].height_mm);
    const double inset = prusa_fill_inset_mm(print, layers[i].height_mm);
    const double width = 0.75 * s - 0.5 * w;
    if (width <= 0) continue;
    bands[i] = difference_of(offset_of(layers[i].outline, -(inset - width)), layers[i].fill);
  }
  return bands;
}

double bridge_excess_mm(const print_model::PrintProfile& print, double height_mm) {
  const double d = print.nozzle_mm;
  return 0.25 * std::numbers::pi * d * d / (d + 0.05) - height_mm;
}

std::vector<ClipperLib::Paths> bridged_areas(const std::vector<LayerShape>& layers,
                                             const std::vector<ClipperLib::Paths>& sparse,
                                             const print_model::PrintProfile& print,
                                             ShellRules rules) {
  std::vector<Paths> bridged(layers.size());
  if (rules == ShellRules::kCuraEngine) return bridged;
  const double anchor = 1.5 * print.nozzle_mm;  // half of three bridge lines
  for_each_layer(1, layers.size(), 16, [&](std::size_t i) {
    const Paths over_air = exposed_surface(layers[i].outline, &layers[i - 1].outline, print);
    Paths over_infill;
    if (i >= 2 && !sparse[i - 1].empty() && !sparse[i - 2].empty()) {
      over_infill = intersection_of(
          intersection_of(difference_of(layers[i].fill, sparse[i]), sparse[i - 1]), sparse[i - 2]);
      over_infill = offset_of(offset_of(over_infill, -anchor), anchor);
    }
    bridged[i] = united(over_air, over_infill);
  });
  return bridged;
}

std::vector<ClipperLib::Paths> sparse_areas(const std::vector<LayerShape>& layers,
                                            const print_model::PrintProfile& print,
                                            ShellRules rules) {
  return rules == ShellRules::kCuraEngine ? cura_sparse(layers, print)
                                          : prusa_sparse(layers, print);
}

}  // namespace rolypoly::layer_model
