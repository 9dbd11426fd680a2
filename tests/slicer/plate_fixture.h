#pragma once
// A small synthetic plate for the slicer tests: U is a 24 mm cube standing on a paraboloid
// base L (toy frame), with two infill levels, the lower half of U at 80 % and the upper
// half at 15 % (the level with more infill volume, U's own density).

#include "slicer/plate.h"
#include "support/solids.h"

namespace rolypoly::slicer::test_fixture {

inline print_model::PrintProfile print_profile(std::string pattern = "gyroid") {
  print_model::PrintProfile p;
  p.id = "standard_0.2mm";
  p.infill_pattern = std::move(pattern);
  return p;
}

inline print_model::PrinterProfile printer_profile() {
  return {"prusa_mk3s", "Original Prusa i3 MK3S", 250, 210, 210, 0.4};
}

constexpr double kA = 0.04, kR = 15.0, kH = kA * kR * kR;  // base height 9 mm
constexpr double kSide = 24.0;

inline Plate cube_plate(const print_model::PrintProfile& print = print_profile()) {
  const mesh::TriangleMesh upper = test::box_mesh(Vec3(-12, -12, kH), Vec3(12, 12, kH + kSide));
  const mesh::TriangleMesh base = test::paraboloid_mesh(kA, kR, 48, 12);
  std::vector<RegionLevel> levels(2);
  levels[0] = {15.0, 0.15, 3000.0, test::box_mesh(Vec3(-13, -13, kH + 12), Vec3(13, 13, kH + 25))};
  levels[1] = {80.0, 0.80, 2500.0, test::box_mesh(Vec3(-13, -13, kH - 1), Vec3(13, 13, kH + 12))};
  const Placement placement = place_on_bed(upper, base, kH, printer_profile());
  return make_plate(upper, base, levels, placement, print, printer_profile());
}

}  // namespace rolypoly::slicer::test_fixture
