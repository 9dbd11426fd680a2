#pragma once
// What a sliced toy really is (issue 7, item 4): the material its G-code deposits, per
// printed object, registered back to the design's toy frame (z up, floor 0, base vertex at
// the origin), the sparse infill deposited in each design region against the design's
// prediction, and the balance verdict of the toy assembled from what will be printed.
//
// Registration uses design.json's plate entry (each object's toy → plate map) when it has
// one; otherwise it matches the measured bounds of each printed object to the design's
// part bounds (design.json's upper.bounds_*): U is printed cut face down (toy z − base
// height), L flipped (x, −y, h − z).
//
// Only sparse infill is compared per region: the design predicts fraction × infill volume
// of each region, and does not share the shell (walls, skins) out among regions. A 100 %
// region counts solid infill as well (slicers print 100 % as solid infill, and then its
// share of the top and bottom skins is in it too).

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/progress.h"
#include "core/result.h"
#include "core/rigid_transform.h"
#include "core/vec.h"
#include "design/toy_check.h"
#include "design/weight_pocket.h"
#include "gcode/measure.h"
#include "mass/mass_properties.h"
#include "record/design_record.h"

namespace rolypoly::verify {

// The plate-frame box around L (its toy bounding box −r…r, 0…h carried by `base_to_plate`),
// grown by 2 mm: deposits inside it are L's.
struct PlateBox {
  Vec3 min_mm = Vec3::Zero(), max_mm = Vec3::Zero();
  bool contains(const Vec3& p) const {
    return (p.array() >= min_mm.array()).all() && (p.array() <= max_mm.array()).all();
  }
};

PlateBox base_plate_box(const record::DesignRecord& design, const RigidTransform& base_to_plate);

// The design grid cell (i + nx·(j + ny·k)) of U that holds a plate point, or −1 off the grid.
int upper_grid_cell(const record::DesignRecord& design, const RigidTransform& upper_to_plate,
                    const Vec3& plate_mm);

// Moments about the plate origin → moments about the toy origin, p_toy = Rᵀ(p − t).
mass::Moments plate_to_toy(const mass::Moments& plate, const RigidTransform& toy_to_plate);

struct RegionCheck {
  double nominal_percent = 0.0;
  double predicted_mm3 = 0.0;  // fraction × infill volume
  double deposited_mm3 = 0.0;  // sparse infill the G-code puts in the region's cells
  double ratio() const { return predicted_mm3 > 0 ? deposited_mm3 / predicted_mm3 : 0.0; }
};

struct PartMeasure {
  gcode::FeatureTotals model;   // toy frame
  mass::MassProperties mass;    // g, mm, g·mm² about its centre of mass
  gcode::ClassTotals by_class;  // plate frame
};

struct VerifyReport {
  gcode::ExtrusionReport extrusion;  // the whole file, plate frame
  std::string registration;          // "design.json plate transform" or "bounds matching"
  RigidTransform upper_to_plate, base_to_plate;  // the registration found
  PartMeasure upper, base;
  gcode::FeatureTotals unassigned;  // model material in neither part
  std::vector<RegionCheck> regions;
  double upper_sparse_outside_regions_mm3 = 0.0;  // U's sparse infill in no design cell
  design::ToyCheck check;                         // from the printed moments
  std::vector<std::string> notes;
};

// Measures `gcode_path` against the design. `options.region_of` is replaced.
// Errors: those of gcode::measure_gcode, kInvalidArgument when the print cannot be
// registered (not two objects, or they do not match the design's parts).
Result<VerifyReport> verify_print(const std::filesystem::path& gcode_path,
                                  const record::DesignRecord& design, gcode::ReadOptions options,
                                  const ProgressFn& progress = {});

}  // namespace rolypoly::verify
