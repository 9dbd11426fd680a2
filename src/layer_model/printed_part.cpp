#include "printed_part.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "clipper_paths.h"
#include "layer_threads.h"
#include "polygon_moments.h"
#include "shell_rules.h"
#include "slice_mesh.h"

namespace rolypoly::layer_model {
namespace {

// The slicer's layers over a part `height` tall: the first layer, then layers of the
// layer height while their middle is still inside the part.
std::vector<PrintedLayer> plan_layers(double bed_mm, double height_mm, double first_mm,
                                      double layer_mm) {
  std::vector<PrintedLayer> layers;
  double bottom = 0.0;
  for (double h = first_mm; bottom + 0.5 * h < height_mm; h = layer_mm) {
    PrintedLayer l;
    l.bottom_mm = bed_mm + bottom;
    l.top_mm = bed_mm + bottom + h;
    l.slice_mm = bed_mm + bottom + 0.5 * h;
    layers.push_back(std::move(l));
    bottom += h;
  }
  return layers;
}

mass::Moments prism(const AreaMoments& a, double bottom, double top) {
  const double h = top - bottom, zc = 0.5 * (bottom + top);
  mass::Moments m;
  m.zeroth = a.area * h;
  m.first = Vec3(a.x * h, a.y * h, a.area * h * zc);
  m.second(0, 0) = a.xx * h;
  m.second(1, 1) = a.yy * h;
  m.second(2, 2) = a.area * (top * top * top - bottom * bottom * bottom) / 3.0;
  m.second(0, 1) = m.second(1, 0) = a.xy * h;
  m.second(0, 2) = m.second(2, 0) = a.x * h * zc;
  m.second(1, 2) = m.second(2, 1) = a.y * h * zc;
  return m;
}

ClipperLib::Paths rectangle(double x0, double y0, double x1, double y1) {
  return {{to_point(x0, y0), to_point(x1, y0), to_point(x1, y1), to_point(x0, y1)}};
}

}  // namespace

ShellRules rules_for_slicer(std::string_view slicer) {
  return slicer == "cura-engine" ? ShellRules::kCuraEngine : ShellRules::kPrusaSlicer;
}

PrintedPart print_part(const mesh::TriangleMesh& part, const print_model::PrintProfile& print,
                       ShellRules rules, const ProgressFn& progress) {
  assert(print.layer_height_mm > 0 && print.first_layer_height() > 0);
  PrintedPart out;
  out.rules = rules;
  if (part.empty()) return out;
  const mesh::BoundingBox box = mesh::bounding_box(part);
  out.layers =
      plan_layers(box.min.z(), box.size().z(), print.first_layer_height(), print.layer_height_mm);
  std::vector<double> slice_z;
  slice_z.reserve(out.layers.size());
  for (const PrintedLayer& l : out.layers) slice_z.push_back(l.slice_mm);
  std::vector<ClipperLib::Paths> outlines = slice_mesh(part, slice_z, progress);
  std::vector<LayerShape> shapes(out.layers.size());
  for (std::size_t i = 0; i < shapes.size(); ++i)
    shapes[i] = {out.layers[i].top_mm - out.layers[i].bottom_mm, std::move(outlines[i]), {}};
  shapes = with_fill_areas(std::move(shapes), print, rules);
  report_progress(progress, "walls and skins", 0.0);
  const std::vector<ClipperLib::Paths> sparse = sparse_areas(shapes, print, rules);
  const std::vector<ClipperLib::Paths> doubled = doubled_bands(shapes, print, rules);
  const std::vector<ClipperLib::Paths> bridged = bridged_areas(shapes, sparse, print, rules);
  report_progress(progress, "walls and skins", 1.0);
  // Each layer's own loops, on the cores.
  for_each_layer(0, shapes.size(), 16, [&](std::size_t i) {
    out.layers[i].outline = to_loops(shapes[i].outline);
    out.layers[i].sparse = to_loops(sparse[i]);
    if (!sparse[i].empty())
      out.layers[i].sparse_edge =
          to_loops(difference_of(sparse[i], offset_of(sparse[i], -kSparseEdgeBandMm)));
    out.layers[i].doubled = to_loops(doubled[i]);
    out.layers[i].bridged = to_loops(bridged[i]);
    out.layers[i].bridge_excess_mm = bridge_excess_mm(print, shapes[i].height_mm);
  });
  return out;
}

namespace {

// Σ over the layers of w(layer) × the prism of its `loops`.
template <typename Weight>
mass::Moments layer_prisms(const PrintedPart& part, Loops PrintedLayer::*loops, Weight weight) {
  mass::Moments m;
  for (const PrintedLayer& l : part.layers)
    if (!(l.*loops).empty()) m += weight(l) * prism(area_moments(l.*loops), l.bottom_mm, l.top_mm);
  return m;
}

double whole(const PrintedLayer&) { return 1.0; }

}  // namespace

mass::Moments solid_moments(const PrintedPart& part) {
  return layer_prisms(part, &PrintedLayer::outline, whole);
}

mass::Moments doubled_moments(const PrintedPart& part) {
  return layer_prisms(part, &PrintedLayer::doubled, whole);
}

mass::Moments bridge_moments(const PrintedPart& part) {
  return layer_prisms(part, &PrintedLayer::bridged, [](const PrintedLayer& l) {
    const double h = l.top_mm - l.bottom_mm;
    return h > 0 ? l.bridge_excess_mm / h : 0.0;
  });
}

mass::Moments sparse_total(const PrintedPart& part) {
  return layer_prisms(part, &PrintedLayer::sparse, whole);
}

namespace {

struct Box {
  ClipperLib::cInt x0, y0, x1, y1;
};

Box box_of(const ClipperLib::Path& p) {
  Box b{p[0].X, p[0].Y, p[0].X, p[0].Y};
  for (const ClipperLib::IntPoint& q : p) {
    b.x0 = std::min(b.x0, q.X);
    b.x1 = std::max(b.x1, q.X);
    b.y0 = std::min(b.y0, q.Y);
    b.y1 = std::max(b.y1, q.Y);
  }
  return b;
}

std::vector<Box> boxes_of(const ClipperLib::Paths& paths) {
  std::vector<Box> boxes;
  boxes.reserve(paths.size());
  for (const ClipperLib::Path& p : paths) boxes.push_back(box_of(p));
  return boxes;
}

// The paths whose boxes meet the band [lo, hi] of x (y when `along_y`): the others neither
// add to nor take from the area inside it, so they are left out of its clipping.
ClipperLib::Paths meeting(const ClipperLib::Paths& paths, const std::vector<Box>& boxes,
                          ClipperLib::cInt lo, ClipperLib::cInt hi, bool along_y) {
  ClipperLib::Paths out;
  for (std::size_t p = 0; p < paths.size(); ++p) {
    const Box& b = boxes[p];
    if (along_y ? b.y1 >= lo && b.y0 <= hi : b.x1 >= lo && b.x0 <= hi) out.push_back(paths[p]);
  }
  return out;
}

// One layer's `loops` cut into the grid cells of its row k, their prisms added into `cells`:
// by rows of cells, then each row by cells.
void add_layer_cells(const PrintedLayer& l, const Loops& loops, const mass::Grid& g, int k,
                     std::vector<mass::Moments>& cells) {
  const ClipperLib::Paths paths = to_paths(loops);
  const std::vector<Box> boxes = boxes_of(paths);
  const double x0 = g.origin.x(), y0 = g.origin.y(), c = g.cell_mm;
  for (int j = 0; j < g.ny; ++j) {
    const ClipperLib::Paths band = rectangle(x0, y0 + j * c, x0 + g.nx * c, y0 + (j + 1) * c);
    const ClipperLib::Paths near = meeting(paths, boxes, band[0][0].Y, band[0][2].Y, true);
    if (near.empty()) continue;
    const ClipperLib::Paths row = intersection_of(near, band);
    if (row.empty()) continue;
    const std::vector<Box> row_boxes = boxes_of(row);
    for (int i = 0; i < g.nx; ++i) {
      const ClipperLib::Paths square =
          rectangle(x0 + i * c, y0 + j * c, x0 + (i + 1) * c, y0 + (j + 1) * c);
      const ClipperLib::Paths in_column =
          meeting(row, row_boxes, square[0][0].X, square[0][1].X, false);
      if (in_column.empty()) continue;
      const ClipperLib::Paths cell = intersection_of(in_column, square);
      if (cell.empty()) continue;
      cells[g.index(i, j, k)] += prism(area_moments(cell), l.bottom_mm, l.top_mm);
    }
  }
}

// Per grid cell, the prisms of each layer's `loops` clipped to the cell.
std::vector<mass::Moments> cell_prisms(const PrintedPart& part, const mass::Grid& g,
                                       Loops PrintedLayer::*loops) {
  std::vector<mass::Moments> cells(g.size());
  const std::size_t n = part.layers.size();
  std::vector<int> row(n);  // the grid row of each layer's slice height
  for (std::size_t i = 0; i < n; ++i)
    row[i] = static_cast<int>(std::floor((part.layers[i].slice_mm - g.origin.z()) / g.cell_mm));
  // Runs of layers on threads of their own, each run whole rows of cells: every cell sums
  // its layers in order on one thread, as one thread doing all would.
  std::vector<std::size_t> bounds = run_bounds(n, threads_for(n, 16));
  for (std::size_t t = 1; t + 1 < bounds.size(); ++t) {
    bounds[t] = std::max(bounds[t], bounds[t - 1]);
    while (bounds[t] > 0 && bounds[t] < n && row[bounds[t]] == row[bounds[t] - 1]) ++bounds[t];
  }
  in_runs(bounds, [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const PrintedLayer& l = part.layers[i];
      if ((l.*loops).empty() || row[i] < 0 || row[i] >= g.nz) continue;
      add_layer_cells(l, l.*loops, g, row[i], cells);
    }
  });
  return cells;
}

}  // namespace

std::vector<mass::Moments> sparse_moments(const PrintedPart& part, const mass::Grid& g) {
  return cell_prisms(part, g, &PrintedLayer::sparse);
}

std::vector<mass::Moments> sparse_edge_moments(const PrintedPart& part, const mass::Grid& g) {
  std::vector<mass::Moments> cells = cell_prisms(part, g, &PrintedLayer::sparse_edge);
  for (mass::Moments& m : cells) m = (1.0 / kSparseEdgeBandMm) * m;
  return cells;
}

}  // namespace rolypoly::layer_model
