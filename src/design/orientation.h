#pragma once
// Bringing the user's mesh into the design frame: millimetres, +z up, the size asked for.

#include <optional>
#include <string_view>

#include "core/result.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::design {

enum class UpAxis { kPosX, kNegX, kPosY, kNegY, kPosZ, kNegZ };

// "+z", "-y", "z" (= +z), … ; "mm", "cm", "m", "in" → millimetres per unit.
Result<UpAxis> parse_up_axis(std::string_view text);
Result<double> parse_units_mm(std::string_view text);
const char* to_string(UpAxis axis);

struct OrientOptions {
  double mm_per_unit = 1.0;
  UpAxis up = UpAxis::kPosZ;
  std::optional<double> height_mm;  // scale so that the model is this tall (after `up`)
  std::optional<double> scale;      // or multiply by this; neither: keep the size
};

struct OrientedMesh {
  mesh::TriangleMesh mesh;
  double scale_applied = 1.0;  // total factor from file units to mm
};

// Precondition: at most one of height_mm and scale is set, both positive.
Result<OrientedMesh> orient_and_scale(mesh::TriangleMesh mesh, const OrientOptions& options);

}  // namespace rolypoly::design
