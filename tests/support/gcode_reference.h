#pragma once
// The tests' own analysis of a sliced toy's G-code: what each part (U, L) really receives,
// computed without src/gcode or src/verify, by other code and another method, so that a test
// can compare verify, postprocess or the print model against a second, independent figure.
// The tests of verify and of the print model use it.
//
// Method:
// - Reading: its own minimal G-code reader (G0/G1, G92, M82/M83, G90/G91, G20/G21; arcs G2/G3
//   and volumetric E are refused). A deposit is positive E on a move with XY travel; pure-E
//   moves (retract, unretract) and negative E while moving (wipes) deposit nothing.
// - Registration by the mesh: each part's outer wall (the slicer's outer-perimeter label only
//   picks which deposits to fit) is matched to the part mesh's sections at the slicing heights
//   (nozzle z − half a layer) by a brute-force search over yaw (every 4°) and a shift grid,
//   then a pattern search down to 1e-4 mm and 1e-4°, minimising the variance of the signed
//   distance of the deposits to the section contours (rasterised signed-distance fields at
//   0.1 mm, bilinear), the wall's inset being free. The part lies on the bed (its lowest
//   point at plate z 0), turned about z only; U prints as designed (cut face down), L flipped
//   half a turn about x.
// - Attribution by where the nozzle is: every deposit is cut into pieces of at most 0.2 mm and
//   each piece belongs to the part whose section (exact polygon test, 0.1 mm tolerance) at its
//   slicing height holds its midpoint, whatever label is open; pieces in no part (skirt, brim,
//   purge) are excluded.
// - Mass: the bead's centre is half a layer under the nozzle; volume = E × filament area;
//   mass and centre of mass per part in the toy frame (z up, floor z = 0, base vertex at the
//   origin); each part has its own density.
//
// An axisymmetric part (L) has no observable yaw: its centre of mass's direction about its axis
// is arbitrary (the yaw found is one of many equally good); toy_com_mm composes it in the worst
// direction (its sideways offset added to U's), as a glued toy may be turned either way.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "core/vec.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::test {

struct ReferencePartSpec {
  std::string name;             // "upper", "base"
  mesh::TriangleMesh toy_mesh;  // toy frame, mm
  bool flipped = false;         // printed turned half a turn about x (L, flat top down)
  bool axisymmetric = false;    // a solid of revolution about the toy's z axis
  double density_g_cm3 = 1.24;
};

struct ReferencePart {
  std::string name;
  double volume_mm3 = 0.0;
  double mass_g = 0.0;
  Vec3 com_toy_mm = Vec3::Zero();
  // Registration: plate = Rz(yaw) · F · p_toy + (shift, z_offset), F = diag(1, −1, −1) when
  // flipped, identity otherwise.
  double yaw_deg = 0.0;
  Vec2 shift_mm = Vec2::Zero();
  double z_offset_mm = 0.0;
  bool flipped = false;
  double fit_rms_mm = 0.0;     // rms of the signed distances about their mean
  double wall_inset_mm = 0.0;  // mean depth of the outer wall inside the section
  std::size_t fit_points = 0;
  std::size_t pieces = 0;  // deposit pieces attributed to the part

  // Plate point → toy frame by the registration.
  Vec3 to_toy(const Vec3& plate_mm) const;
};

struct ReferenceAnalysis {
  std::vector<ReferencePart> parts;  // in the order of the specs
  double excluded_mm3 = 0.0;         // deposits in no part
  double total_mm3 = 0.0;            // every deposit
  double filament_diameter_mm = 0.0;
  double toy_mass_g = 0.0;
  Vec3 toy_com_mm = Vec3::Zero();  // axisymmetric parts' offsets in the worst direction

  const ReferencePart* part(const std::string& name) const;
};

struct ReferenceOptions {
  // Filament diameter when the file does not state it (PrusaSlicer's trailing config does,
  // CuraEngine run alone does not); given, it overrides the file.
  std::optional<double> filament_diameter_mm;
};

// Errors: kIo when unreadable, kParse for G-code it does not handle (arcs, volumetric E) or no
// filament diameter, kInvalidArgument when a part's outer wall is not found or fits nowhere.
Result<ReferenceAnalysis> analyse_gcode_reference(const std::filesystem::path& gcode,
                                                  const std::vector<ReferencePartSpec>& parts,
                                                  const ReferenceOptions& options = {});

// U and L of a rolypoly design folder (upper.stl, base.stl in the toy frame, the density in
// design.json), L axisymmetric. Errors: kIo/kParse when the folder's files cannot be read.
Result<std::vector<ReferencePartSpec>> reference_parts_of_design(
    const std::filesystem::path& design_folder);

}  // namespace rolypoly::test
