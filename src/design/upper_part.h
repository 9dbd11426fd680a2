#pragma once
// Preparing U (docs/design.md, "Parts and frame"): its bottom cut flat at the interface, the
// axis through the footprint, the footprint radius r_u, and the alignment socket that
// takes the base's peg.

#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::design {

struct PegOptions {
  bool enabled = true;
  double radius_mm = 3.0;
  double height_mm = 4.0;
  double clearance_mm = 0.2;  // radial and at the socket's ceiling, for the printed fit
  double wall_mm = 1.2;       // material kept around the socket
};

struct UpperPartOptions {
  std::optional<double> cut_height_mm;  // above U's lowest point; default just above it
  PegOptions peg;
};

struct Peg {
  bool present = false;
  Vec2 center_mm = Vec2::Zero();  // on the interface, in U's frame
  double radius_mm = 0.0;
  double height_mm = 0.0;
  double clearance_mm = 0.0;
  double socket_radius_mm() const { return radius_mm + clearance_mm; }
  double socket_depth_mm() const { return height_mm + clearance_mm; }
};

struct PreparedUpper {
  // U cut and capped, with its socket, in U's frame: the axis is x = y = 0 (through the
  // footprint's area centroid), the interface is z = 0.
  mesh::TriangleMesh mesh;
  double cut_height_mm = 0.0;        // above the oriented mesh's lowest point
  double footprint_radius_mm = 0.0;  // r_u: farthest footprint point from the axis
  double footprint_area_mm2 = 0.0;
  double height_mm = 0.0;         // above the interface
  Vec3 offset_mm = Vec3::Zero();  // U frame = oriented input frame + offset
  Peg peg;
  std::vector<std::string> notes;  // what was decided and why, for the report
};

// The default cut: just above the lowest point, so that the footprint is a real area.
double default_cut_height_mm(double model_height_mm);

// Precondition: `oriented` is a closed, outward-oriented solid in mm with +z up.
Result<PreparedUpper> prepare_upper(const mesh::TriangleMesh& oriented,
                                    const UpperPartOptions& options);

// A closed cylinder mesh around the vertical axis through `center`, from z0 to z1.
mesh::TriangleMesh cylinder_mesh(const Vec2& center, double radius_mm, double z0, double z1,
                                 int segments);

// Points of a circle, counter-clockwise.
std::vector<Vec2> circle_points(const Vec2& center, double radius_mm, int segments);

}  // namespace rolypoly::design
