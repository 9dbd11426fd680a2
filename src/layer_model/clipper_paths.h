#pragma once
// Clipper 6 (libpolyclipping), the polygon library PrusaSlicer itself builds on, works in
// integer coordinates: the layer model's outlines are nanometres on that grid, as
// PrusaSlicer's are (its SCALING_FACTOR), so offsets and booleans are exact integers.

#include <clipper.hpp>

#include <cmath>
#include <vector>

#include "core/vec.h"

namespace rolypoly::layer_model {

inline constexpr double kUnitsPerMm = 1e6;

inline ClipperLib::IntPoint to_point(double x_mm, double y_mm) {
  return {static_cast<ClipperLib::cInt>(std::llround(x_mm * kUnitsPerMm)),
          static_cast<ClipperLib::cInt>(std::llround(y_mm * kUnitsPerMm))};
}

inline ClipperLib::Paths to_paths(const std::vector<std::vector<Vec2>>& loops) {
  ClipperLib::Paths out;
  out.reserve(loops.size());
  for (const std::vector<Vec2>& loop : loops) {
    ClipperLib::Path& p = out.emplace_back();
    p.reserve(loop.size());
    for (const Vec2& v : loop) p.push_back(to_point(v.x(), v.y()));
  }
  return out;
}

inline std::vector<std::vector<Vec2>> to_loops(const ClipperLib::Paths& paths) {
  std::vector<std::vector<Vec2>> out;
  out.reserve(paths.size());
  for (const ClipperLib::Path& p : paths) {
    std::vector<Vec2>& loop = out.emplace_back();
    loop.reserve(p.size());
    for (const ClipperLib::IntPoint& q : p) loop.emplace_back(q.X / kUnitsPerMm, q.Y / kUnitsPerMm);
  }
  return out;
}

// Booleans with the non-zero rule: overlapping shells of a mesh are one solid, as the
// slicers take them.
ClipperLib::Paths union_of(const ClipperLib::Paths& a);
ClipperLib::Paths intersection_of(const ClipperLib::Paths& a, const ClipperLib::Paths& b);
ClipperLib::Paths difference_of(const ClipperLib::Paths& a, const ClipperLib::Paths& b);
// Grown by delta_mm (shrunk when negative), mitred corners (PrusaSlicer's perimeters use a
// miter limit of 3) or square ones.
ClipperLib::Paths offset_of(const ClipperLib::Paths& a, double delta_mm, bool square = false);

}  // namespace rolypoly::layer_model
