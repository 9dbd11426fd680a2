#pragma once
// Area moments of closed loops (signed: counter-clockwise loops add, clockwise holes take
// away), exact for the polygons, by Green's theorem edge by edge.

#include "clipper_paths.h"
#include "printed_part.h"

namespace rolypoly::layer_model {

struct AreaMoments {
  double area = 0.0;        // mm²
  double x = 0.0, y = 0.0;  // ∫x dA, ∫y dA
  double xx = 0.0, yy = 0.0, xy = 0.0;
};

AreaMoments area_moments(const Loops& loops);
AreaMoments area_moments(const ClipperLib::Paths& paths);

}  // namespace rolypoly::layer_model
