#pragma once
// What a sliced toy really is: the material its G-code deposits on each part, found in the
// G-code itself and registered to the design's toy frame (z up, floor 0, base vertex at the
// origin), the sparse infill deposited in each design region against the design's
// prediction, and the balance verdict of the toy assembled from what will be printed.
//
// Each part is found by fitting its mesh to the G-code's outer walls (verify/registration.h;
// design.json's plate placement is a first guess), and every deposit, retraction and
// unretraction belongs to the part under the nozzle (verify/attribution.h). A G-code that
// does not print this design is an error with its cause named: another shape or scale,
// modifiers missing, other layer heights, a post-processing report of another design, an
// unstated filament diameter that cannot be right (docs/gcode_attribution.md).
//
// Only sparse infill is compared per region: the design predicts fraction × infill volume
// of each region, and does not share the shell (walls, skins) out among regions. A 100 %
// region counts solid infill as well (slicers print 100 % as solid infill, and then its
// share of the top and bottom skins is in it too).

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/progress.h"
#include "core/result.h"
#include "core/rigid_transform.h"
#include "core/vec.h"
#include "design/stance.h"
#include "design/toy_check.h"
#include "design/weight_pocket.h"
#include "gcode/measure.h"
#include "mass/mass_properties.h"
#include "mesh/triangle_mesh.h"
#include "record/design_record.h"
#include "verify/registration.h"
#include "verify/verdict.h"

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

// A design as verify and postprocess check a G-code against it: its record (design.json) and
// the part meshes beside it, in the toy frame, which registration fits to the G-code.
struct Design {
  record::DesignRecord record;
  std::shared_ptr<const mesh::TriangleMesh> upper_mesh, base_mesh;
  std::string hash;  // record::design_hash, for postprocess's report block
  // L is a solid of revolution (its peg, if any, on the axis): its turn about z cannot be
  // seen in a G-code, nor does it matter how it is glued.
  bool base_axisymmetric() const;
};

// Reads design.json (record::read_design_record) and the part meshes it names beside it.
// Errors: those of read_design_record; kIo naming the mesh when one cannot be read.
Result<Design> load_design(const std::filesystem::path& design_json);

// The design with meshes already at hand (tests, the slicer loop).
Design make_design(record::DesignRecord record, mesh::TriangleMesh upper_mesh,
                   mesh::TriangleMesh base_mesh);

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
  gcode::FeatureTotals model;                       // toy frame
  mass::MassProperties mass;                        // g, mm, g·mm² about its centre of mass
  gcode::ClassTotals by_class;                      // toy frame
  PartFit fit;                                      // where it was found
  double retracted_mm = 0.0, unretracted_mm = 0.0;  // filament, with the nozzle over it
  std::map<std::string, double> volume_by_object_label_mm3;  // labels open over it
};

struct VerifyOptions {
  std::optional<double> filament_diameter_mm;        // overrides the file's
  double max_lean_deg = design::kDefaultMaxLeanDeg;  // a rest lean beyond this: "leans"
  // The parts' placement found before (postprocess measures its corrected file with the
  // registration of the original): registration is then skipped.
  std::optional<std::pair<PartFit, PartFit>> registration;
};

struct VerifyReport {
  gcode::ExtrusionReport extrusion;  // file facts, and the excluded material (plate frame)
  std::string registration;          // how the parts were found, in words
  RigidTransform upper_to_plate, base_to_plate;  // the registration found
  PartMeasure upper, base;
  std::map<std::string, double> excluded_by_feature_mm3;  // in no part, by the slicer's label
  double excluded_retracted_mm = 0.0;
  std::vector<RegionCheck> regions;
  double upper_sparse_outside_regions_mm3 = 0.0;  // U's sparse infill in no design cell
  double layer_height_mm = 0.0;                   // measured: the most common under U
  design::ToyCheck check;                         // from the printed moments
  VerdictSummary verdict;
  std::vector<std::string> notes;
};

// Measures `gcode_path` against the design.
// Errors: kIo/kParse/kLimit reading the G-code; kInvalidArgument when the G-code does not
// print this design (the cause named) or its filament diameter is unknown.
Result<VerifyReport> verify_print(const std::filesystem::path& gcode_path, const Design& design,
                                  const VerifyOptions& options, const ProgressFn& progress = {});
// The same with the filament diameter of `read` (its other fields are not used).
Result<VerifyReport> verify_print(const std::filesystem::path& gcode_path, const Design& design,
                                  const gcode::ReadOptions& read, const ProgressFn& progress = {});

}  // namespace rolypoly::verify
