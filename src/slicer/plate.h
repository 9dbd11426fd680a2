#pragma once
// The build plate a slicer receives: U on its cut face and L on its flat top, side by side
// on the printer's bed, each with the rigid map from the toy frame to the plate, and U's
// infill levels as modifier volumes in plate coordinates. Both 3MF flavours and the
// command-line slicing jobs are made from this one plate, so they cannot disagree.

#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "core/rigid_transform.h"
#include "core/vec.h"
#include "mesh/triangle_mesh.h"
#include "print_model/profiles.h"

namespace rolypoly::slicer {

mesh::TriangleMesh transformed(const mesh::TriangleMesh& m, const RigidTransform& t);

// Where the two parts go: U with its cut face (toy z = base height) on the bed, L turned
// a half turn about x (flat top on the bed, dome up: no supports), side by side with a
// gap along x (along y when only that fits the bed), the pair centred on the bed.
struct Placement {
  RigidTransform upper, base;
};
Placement place_on_bed(const mesh::TriangleMesh& upper_toy, const mesh::TriangleMesh& base_toy,
                       double base_height_mm, const print_model::PrinterProfile& printer,
                       double gap_mm = 10.0);

// How two parts of these sizes (x, y, z extents as they stand on the bed) fit a printer side
// by side with a gap: the largest uniform scale of both that still fits (1 or more: they
// fit), whether the pair goes along y, and which limit binds.
struct BuildVolumeFit {
  double scale_to_fit = 1.0;
  bool along_y = false;
  std::string binding;  // e.g. "the upper part is 394.0 mm tall; the printer prints 210 mm"
  bool fits() const { return scale_to_fit >= 1.0 - 1e-9; }
};
BuildVolumeFit build_volume_fit(const Vec3& upper_size_mm, const Vec3& base_size_mm,
                                const print_model::PrinterProfile& printer, double gap_mm = 10.0);

// One density level of U, toy frame.
struct RegionLevel {
  double nominal_percent = 0.0;    // slicer setting
  double fraction = 0.0;           // real volume fraction the design assumed
  double infill_volume_mm3 = 0.0;  // sparse-infill volume of U in the region
  mesh::TriangleMesh region;       // closed, toy frame
};

struct Modifier {
  std::string name;
  double nominal_percent = 0.0;
  std::size_t level = 0;    // index into the levels it was made from
  mesh::TriangleMesh mesh;  // plate coordinates
};

struct PlateObject {
  std::string name;
  mesh::TriangleMesh mesh;  // plate coordinates
  RigidTransform toy_to_plate;
  double fill_percent = 0.0;  // the object's own infill density
  int level = -1;             // the level that density comes from, -1 for none
  std::vector<Modifier> modifiers;
  // The part's filament (docs/materials.md), when the design named one: the slicer files then
  // give it its flow, and each part its own extruder when the two differ.
  std::optional<print_model::Material> material;
};

struct Plate {
  std::vector<PlateObject> objects;  // "upper" then "base"
  print_model::PrintProfile print;
  print_model::PrinterProfile printer;

  // The parts use different filaments (each then gets its own extruder in the slicer files).
  bool parts_differ_in_material() const;
  // The slicer needs to be told the filaments: they differ, or one's flow is not 1.
  bool carries_materials() const;
};

// U's own density is the level with the most sparse-infill volume (the lowest of equals);
// every other level becomes a modifier. L is solid (100 %), without modifiers.
// Preconditions: the meshes are closed and non-empty; levels may be empty (U then gets
// `default_percent`).
Plate make_plate(const mesh::TriangleMesh& upper_toy, const mesh::TriangleMesh& base_toy,
                 const std::vector<RegionLevel>& levels, const Placement& placement,
                 const print_model::PrintProfile& print, const print_model::PrinterProfile& printer,
                 double default_percent = 20.0);

// kInfeasible, saying which part and by how much, when a part leaves the bed or is taller
// than the printer allows.
Status check_fits_bed(const Plate& plate);

}  // namespace rolypoly::slicer
