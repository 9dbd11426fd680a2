#pragma once
// A rigid map of 3D space: p' = rotation · p + translation_mm. The toy → plate maps of
// design.json, the slicers' object placements and the registration of a printed part are
// all of this form.

#include <cmath>

#include "core/vec.h"

namespace rolypoly {

struct RigidTransform {
  Mat3 rotation = Mat3::Identity();
  Vec3 translation_mm = Vec3::Zero();

  Vec3 apply(const Vec3& p) const { return rotation * p + translation_mm; }
  Vec3 apply_inverse(const Vec3& p) const { return rotation.transpose() * (p - translation_mm); }
  RigidTransform inverse() const {
    return {rotation.transpose(), -(rotation.transpose() * translation_mm)};
  }
  // this ∘ other: first other, then this.
  RigidTransform operator*(const RigidTransform& other) const {
    return {rotation * other.rotation, rotation * other.translation_mm + translation_mm};
  }
  // Orthonormal with determinant +1 (no mirror, no scale), to 1e-9, and finite.
  bool is_proper() const {
    return translation_mm.allFinite() && rotation.allFinite() &&
           (rotation.transpose() * rotation - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-9 &&
           std::abs(rotation.determinant() - 1.0) < 1e-9;
  }
};

}  // namespace rolypoly
