#pragma once
// A regular grid of cubic cells: the regions the infill optimiser gives densities to.

#include <cassert>
#include <cstddef>

#include "core/vec.h"

namespace rolypoly::mass {

struct Grid {
  Vec3 origin = Vec3::Zero();  // corner of cell (0, 0, 0)
  double cell_mm = 1.0;
  int nx = 0, ny = 0, nz = 0;

  std::size_t size() const { return static_cast<std::size_t>(nx) * ny * nz; }
  std::size_t index(int i, int j, int k) const {
    assert(i >= 0 && i < nx && j >= 0 && j < ny && k >= 0 && k < nz);
    return (static_cast<std::size_t>(k) * ny + j) * nx + i;
  }
  Vec3 cell_min(int i, int j, int k) const { return origin + cell_mm * Vec3(i, j, k); }
  Vec3 cell_center(std::size_t index) const {
    const int i = static_cast<int>(index % nx);
    const int j = static_cast<int>((index / nx) % ny);
    const int k = static_cast<int>(index / (static_cast<std::size_t>(nx) * ny));
    return cell_min(i, j, k) + Vec3::Constant(0.5 * cell_mm);
  }
};

// The smallest grid of `cell_mm` cells, with corner at a multiple of cell_mm from
// `anchor`, that covers the box [min, max] with at least `pad_mm` to spare.
Grid grid_covering(const Vec3& min, const Vec3& max, double cell_mm, const Vec3& anchor,
                   double pad_mm);

}  // namespace rolypoly::mass
