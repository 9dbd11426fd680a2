#include "polygon_moments.h"

namespace rolypoly::layer_model {
namespace {

template <typename Loop, typename Coord>
void add_loop(const Loop& loop, Coord coord, AreaMoments& m) {
  const std::size_t n = loop.size();
  for (std::size_t e = 0; e < n; ++e) {
    const auto [x0, y0] = coord(loop[e]);
    const auto [x1, y1] = coord(loop[(e + 1) % n]);
    const double c = x0 * y1 - x1 * y0;
    m.area += c / 2.0;
    m.x += c * (x0 + x1) / 6.0;
    m.y += c * (y0 + y1) / 6.0;
    m.xx += c * (x0 * x0 + x0 * x1 + x1 * x1) / 12.0;
    m.yy += c * (y0 * y0 + y0 * y1 + y1 * y1) / 12.0;
    m.xy += c * (x0 * y1 + 2.0 * x0 * y0 + 2.0 * x1 * y1 + x1 * y0) / 24.0;
  }
}

}  // namespace

AreaMoments area_moments(const Loops& loops) {
  AreaMoments m;
  for (const std::vector<Vec2>& loop : loops)
    add_loop(
        loop,
        [](const Vec2& v) {
          return std::pair{v.x(), v.y()};
        },
        m);
  return m;
}

AreaMoments area_moments(const ClipperLib::Paths& paths) {
  AreaMoments m;
  for (const ClipperLib::Path& p : paths)
    add_loop(
        p,
        [](const ClipperLib::IntPoint& q) {
          return std::pair{q.X / kUnitsPerMm, q.Y / kUnitsPerMm};
        },
        m);
  return m;
}

}  // namespace rolypoly::layer_model
