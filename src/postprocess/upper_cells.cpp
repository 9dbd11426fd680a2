#include "upper_cells.h"

#include <cmath>

namespace rolypoly::postprocess {

UpperCells::UpperCells(const record::DesignRecord& design, const RigidTransform& upper_to_plate,
                       const RigidTransform& base_to_plate)
    : design_(&design), upper_(upper_to_plate) {
  const std::size_t cells = design.grid.size();
  correctable_.assign(cells, 0);
  for (const record::RegionRecord& region : design.regions) {
    if (region.nominal_percent >= 99.95) continue;
    for (int c : region.cells) correctable_[static_cast<std::size_t>(c)] = 1;
  }
  base_box_ = verify::base_plate_box(design, base_to_plate);
}

Vec3 UpperCells::to_toy(const Vec3& plate_mm) const {
  return upper_.rotation.transpose() * (plate_mm - upper_.translation_mm);
}

int UpperCells::cell_of(const Vec3& plate_mm) const {
  if (base_box_.contains(plate_mm)) return -1;
  const int c = verify::upper_grid_cell(*design_, upper_, plate_mm);
  if (c < 0) return -1;
  return correctable_[static_cast<std::size_t>(c)] ? c : -1;
}

}  // namespace rolypoly::postprocess
