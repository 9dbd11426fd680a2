#pragma once
// Where on the plate each design cell of U was printed: the design's region grid (toy
// frame) carried to the plate by the registration verify found. Only cells of regions below
// 100 % can be corrected: a solid region is printed as solid infill, which is left alone.

#include <vector>

#include "core/vec.h"
#include "verify/verify.h"

namespace rolypoly::postprocess {

class UpperCells {
 public:
  // `upper_to_plate` and `base_to_plate` are the registration (verify::VerifyReport).
  UpperCells(const record::DesignRecord& design, const RigidTransform& upper_to_plate,
             const RigidTransform& base_to_plate);

  // The grid index of the correctable cell holding a plate point, or -1 (outside U's
  // sparse regions, or inside L's footprint).
  int cell_of(const Vec3& plate_mm) const;
  Vec3 to_toy(const Vec3& plate_mm) const;
  int cell_count() const { return static_cast<int>(correctable_.size()); }

 private:
  const record::DesignRecord* design_;
  RigidTransform upper_;
  verify::PlateBox base_box_;
  std::vector<char> correctable_;
};

}  // namespace rolypoly::postprocess
