#include "mass/grid.h"

#include <cmath>

namespace rolypoly::mass {

Grid grid_covering(const Vec3& min, const Vec3& max, double cell_mm, const Vec3& anchor,
                   double pad_mm) {
  assert(cell_mm > 0);
  Grid g;
  g.cell_mm = cell_mm;
  Vec3 lo, hi;
  for (int a = 0; a < 3; ++a) {
    lo[a] = anchor[a] + cell_mm * std::floor((min[a] - pad_mm - anchor[a]) / cell_mm);
    hi[a] = anchor[a] + cell_mm * std::ceil((max[a] + pad_mm - anchor[a]) / cell_mm);
  }
  g.origin = lo;
  g.nx = std::max(1, static_cast<int>(std::lround((hi.x() - lo.x()) / cell_mm)));
  g.ny = std::max(1, static_cast<int>(std::lround((hi.y() - lo.y()) / cell_mm)));
  g.nz = std::max(1, static_cast<int>(std::lround((hi.z() - lo.z()) / cell_mm)));
  return g;
}

}  // namespace rolypoly::mass
