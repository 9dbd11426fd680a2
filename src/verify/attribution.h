#pragma once
// Every millimetre of filament to where it was laid (docs/gcode_attribution.md): each deposit,
// cut into pieces of at most 0.5 mm, belongs to the part whose section at the piece's height
// (the bead's centre, half a layer under the nozzle, which is also where the slicer cut)
// holds it, within a tolerance; retractions, wipes and unretractions belong to the part under
// the nozzle when they happen. The slicer's labels decide nothing: a piece in no part (skirt,
// brim, purge, wipe tower, start code) is excluded, whatever label is open. Labels are only
// reported next to the result (which object labels were open over each part).

#include <array>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/rigid_transform.h"
#include "gcode/measure.h"
#include "gcode/toolpath.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::verify {

struct PlacedPart {
  const mesh::TriangleMesh* mesh = nullptr;  // toy frame
  RigidTransform toy_to_plate;
  // Optional: a region index ≥ 0 for a toy-frame point of this part (U's design levels), or
  // −1; by_region then has `regions` entries.
  std::function<int(const Vec3& toy_mm)> region_of;
  int regions = 0;
};

struct PartMaterial {
  gcode::ClassTotals by_class;                // toy frame, mm³ and filament mm
  std::vector<gcode::ClassTotals> by_region;  // toy frame
  gcode::ClassTotals outside_regions;
  double retracted_mm = 0.0, unretracted_mm = 0.0;  // filament, where the nozzle was
  std::size_t retracts = 0, unretracts = 0;
  std::map<std::string, double> volume_by_object_label_mm3;  // the labels open over the part
  double lowest_z_mm = 0.0, highest_z_mm = 0.0;              // toy frame, of its deposits
  double outer_wall_mm3 = 0.0;                               // under an outer-wall label
  // Volume by the height of the layer it was laid in, in whole µm.
  std::map<long, double> volume_by_layer_height_um;
};

struct Attribution {
  std::vector<PartMaterial> parts;
  gcode::ClassTotals excluded;  // plate frame: in no part
  std::map<std::string, double> excluded_by_feature_mm3;
  double excluded_retracted_mm = 0.0, excluded_unretracted_mm = 0.0;
  std::size_t pieces = 0;
};

struct AttributionOptions {
  double piece_mm = 0.5;
  double tolerance_mm = 0.1;  // a piece this close outside a section is still on the part
  double filament_area_mm2 = 0.0;
  bool linear_is_volumetric = false;  // PrusaSlicer's use_volumetric_e
};

Attribution attribute_toolpath(const gcode::Toolpath& path, const gcode::LayerTable& layers,
                               const std::vector<PlacedPart>& parts,
                               const AttributionOptions& options);

}  // namespace rolypoly::verify
