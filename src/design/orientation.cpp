#include "design/orientation.h"

#include <cmath>
#include <string>

#include <fmt/core.h>

namespace rolypoly::design {

Result<UpAxis> parse_up_axis(std::string_view t) {
  std::string s(t);
  if (!s.empty() && s[0] != '+' && s[0] != '-') s = "+" + s;
  if (s == "+x") return UpAxis::kPosX;
  if (s == "-x") return UpAxis::kNegX;
  if (s == "+y") return UpAxis::kPosY;
  if (s == "-y") return UpAxis::kNegY;
  if (s == "+z") return UpAxis::kPosZ;
  if (s == "-z") return UpAxis::kNegZ;
  return make_error(ErrorCode::kInvalidArgument,
                    fmt::format("--up must be one of +x -x +y -y +z -z, not \"{}\"", t));
}

const char* to_string(UpAxis a) {
  switch (a) {
    case UpAxis::kPosX:
      return "+x";
    case UpAxis::kNegX:
      return "-x";
    case UpAxis::kPosY:
      return "+y";
    case UpAxis::kNegY:
      return "-y";
    case UpAxis::kPosZ:
      return "+z";
    case UpAxis::kNegZ:
      return "-z";
  }
  return "+z";
}

Result<double> parse_units_mm(std::string_view t) {
  if (t == "mm") return 1.0;
  if (t == "um" || t == "µm") return 0.001;
  if (t == "cm") return 10.0;
  if (t == "m") return 1000.0;
  if (t == "in" || t == "inch") return 25.4;
  return make_error(ErrorCode::kInvalidArgument,
                    fmt::format("--units must be mm, cm, m, in or um, not \"{}\"", t));
}

Result<OrientedMesh> orient_and_scale(mesh::TriangleMesh m, const OrientOptions& o) {
  assert(!(o.height_mm && o.scale));
  // Proper rotations taking the given axis to +z (determinant +1: orientation is kept).
  auto rotate = [&](const Vec3& p) -> Vec3 {
    switch (o.up) {
      case UpAxis::kPosX:
        return Vec3(-p.z(), p.y(), p.x());
      case UpAxis::kNegX:
        return Vec3(p.z(), p.y(), -p.x());
      case UpAxis::kPosY:
        return Vec3(p.x(), -p.z(), p.y());
      case UpAxis::kNegY:
        return Vec3(p.x(), p.z(), -p.y());
      case UpAxis::kPosZ:
        return p;
      case UpAxis::kNegZ:
        return Vec3(p.x(), -p.y(), -p.z());
    }
    return p;
  };
  for (Vec3& p : m.vertices) p = rotate(p) * o.mm_per_unit;
  OrientedMesh out;
  out.scale_applied = o.mm_per_unit;
  const mesh::BoundingBox box = mesh::bounding_box(m);
  double factor = 1.0;
  if (o.height_mm) {
    const double h = box.size().z();
    if (!(h > 0))
      return make_error(ErrorCode::kInvalidMesh, "the mesh is flat along its up axis; check --up");
    factor = *o.height_mm / h;
  } else if (o.scale) {
    factor = *o.scale;
  }
  if (factor != 1.0)
    for (Vec3& p : m.vertices) p *= factor;
  out.scale_applied *= factor;
  out.mesh = std::move(m);
  return out;
}

}  // namespace rolypoly::design
