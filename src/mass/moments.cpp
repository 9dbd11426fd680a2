#include "mass/moments.h"

#include <cassert>

namespace rolypoly::mass {

Moments Moments::translated(const Vec3& t) const {
  // ∫ (p+t)(p+t)ᵀ = S + F tᵀ + t Fᵀ + V t tᵀ
  Moments m;
  m.zeroth = zeroth;
  m.first = first + zeroth * t;
  m.second = second + first * t.transpose() + t * first.transpose() + zeroth * t * t.transpose();
  return m;
}

Vec3 Moments::centroid() const {
  assert(zeroth != 0.0 && "centroid of a body without volume");
  return first / zeroth;
}

Mat3 Moments::inertia_about_centroid() const {
  const Vec3 c = centroid();
  const Mat3 central = second - zeroth * c * c.transpose();  // ∫ q qᵀ
  return central.trace() * Mat3::Identity() - central;
}

}  // namespace rolypoly::mass
