#pragma once
// Model space is double millimetres, z up (docs/design.md, "Parts and frame").

#include <Eigen/Dense>  // Core with cross products (Geometry) and determinants (LU)

namespace rolypoly {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;
using Mat3 = Eigen::Matrix3d;

}  // namespace rolypoly
