#pragma once
// Where each part of the design lies in a G-code file, found from the G-code itself
// (docs/gcode_attribution.md): the slicer's outer walls are grouped into the objects it
// printed (connected in plan view; object labels only name them), and each part's mesh is
// fitted to them — translation and turn about z, since slicers arrange and may turn the
// parts — by minimising the distance of the outer walls to the mesh's sections at the
// heights the slicer cut (the nozzle height less half a layer), with the wall's depth inside
// the outline a free parameter (Gauss–Newton on point-to-contour distances, from the
// design's plate placement, a yaw scan and the walls' centroid). design.json's plate
// placement is a first guess only.
//
// A part printed at another size is told apart by a refit with a free scale.

#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "core/rigid_transform.h"
#include "gcode/toolpath.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::verify {

struct PartToFind {
  std::string name;                          // "U", "L"
  std::string mesh_file;                     // "upper.stl", for messages
  const mesh::TriangleMesh* mesh = nullptr;  // toy frame
  bool flipped = false;        // printed turned half a turn about x (L: flat top down)
  bool either_way_up = false;  // when not found as `flipped` says, look for it the other way
  bool axisymmetric = false;   // a solid of revolution: its turn is not observable
  std::optional<RigidTransform> first_guess;  // design.json's plate placement
};

struct PartFit {
  RigidTransform toy_to_plate;  // p_plate = R p_toy + t, R = Rz(yaw)·F
  double yaw_deg = 0.0;         // in [0, 360)
  double rms_mm = 0.0;          // of the outer walls about their mean depth, points within 0.5 mm
  double wall_inset_mm = 0.0;   // mean depth of the outer wall inside the outline
  double far_fraction = 0.0;    // outer-wall points more than 0.5 mm from the outline
  std::size_t points = 0, layers = 0;
  std::vector<std::string> object_labels;  // labels open on these outer walls
  double moved_from_guess_mm = 0.0;        // how far the part lies from design.json's placement
  double turned_from_guess_deg = 0.0;
  bool yaw_observed = true;  // false for an axisymmetric part (yaw kept at the guess)
  bool flipped = false;      // printed turned half a turn about x
};

struct RegistrationOptions {
  double far_mm = 0.5;             // a point this far from the outline is off the mesh
  double max_far_fraction = 0.05;  // more than this: the part is not the mesh
  double max_rms_mm = 0.15;
};

// Errors: kInvalidArgument with the cause named when the G-code has no outer-wall labels, has
// no object that fits a part ("U's outline does not match upper.stl: 12 % of its perimeters
// lie more than 0.5 mm from the mesh"), or prints a part at another scale.
Result<std::vector<PartFit>> register_parts(const gcode::Toolpath& path,
                                            const gcode::LayerTable& layers,
                                            const std::vector<PartToFind>& parts,
                                            const RegistrationOptions& options = {});

}  // namespace rolypoly::verify
