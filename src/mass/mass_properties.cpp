#include "mass/mass_properties.h"

#include <array>
#include <cstddef>

namespace rolypoly::mass {
namespace {

// Kahan-compensated accumulator for the ten distinct raw sums.
struct CompensatedSums {
  std::array<double, 10> sum{};
  std::array<double, 10> carry{};

  void add(const std::array<double, 10>& block) {
    for (std::size_t i = 0; i < sum.size(); ++i) {
      const double y = block[i] - carry[i];
      const double t = sum[i] + y;
      carry[i] = (t - sum[i]) - y;
      sum[i] = t;
    }
  }
};

}  // namespace

Moments solid_moments(const mesh::TriangleMesh& mesh) {
  const mesh::BoundingBox box = mesh::bounding_box(mesh);
  const Vec3 origin = 0.5 * (box.min + box.max);
  const Vec3* v = mesh.vertices.data();

  // Per tetrahedron (origin, a, b, c) with D = a·(b×c) and s = a+b+c:
  //   ∫dV = D/6,  ∫p dV = D s/24,  ∫p_i p_j dV = D (s_i s_j + Σ_k a_i a_j) / 120.
  // Sums run in blocks of plain doubles (fast, vectorisable) folded into Kahan sums.
  constexpr std::size_t kBlock = 512;
  CompensatedSums total;
  const std::size_t n = mesh.triangles.size();
  for (std::size_t begin = 0; begin < n; begin += kBlock) {
    const std::size_t end = begin + kBlock < n ? begin + kBlock : n;
    double d0 = 0, fx = 0, fy = 0, fz = 0, sxx = 0, syy = 0, szz = 0, sxy = 0, sxz = 0, syz = 0;
    for (std::size_t t = begin; t < end; ++t) {
      const mesh::Triangle& tri = mesh.triangles[t];
      const double ax = v[tri[0]].x() - origin.x(), ay = v[tri[0]].y() - origin.y(),
                   az = v[tri[0]].z() - origin.z();
      const double bx = v[tri[1]].x() - origin.x(), by = v[tri[1]].y() - origin.y(),
                   bz = v[tri[1]].z() - origin.z();
      const double cx = v[tri[2]].x() - origin.x(), cy = v[tri[2]].y() - origin.y(),
                   cz = v[tri[2]].z() - origin.z();
      const double d = ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx);
      const double sx = ax + bx + cx, sy = ay + by + cy, sz = az + bz + cz;
      d0 += d;
      fx += d * sx;
      fy += d * sy;
      fz += d * sz;
      sxx += d * (sx * sx + ax * ax + bx * bx + cx * cx);
      syy += d * (sy * sy + ay * ay + by * by + cy * cy);
      szz += d * (sz * sz + az * az + bz * bz + cz * cz);
      sxy += d * (sx * sy + ax * ay + bx * by + cx * cy);
      sxz += d * (sx * sz + ax * az + bx * bz + cx * cz);
      syz += d * (sy * sz + ay * az + by * bz + cy * cz);
    }
    total.add({d0, fx, fy, fz, sxx, syy, szz, sxy, sxz, syz});
  }
  const auto& s = total.sum;
  Moments local;
  local.zeroth = s[0] / 6.0;
  local.first = Vec3(s[1], s[2], s[3]) / 24.0;
  local.second << s[4], s[7], s[8],  //
      s[7], s[5], s[9],              //
      s[8], s[9], s[6];
  local.second /= 120.0;
  return local.translated(origin);
}

MassProperties mass_properties_of_mass(const Moments& m) {
  MassProperties p;
  p.mass_g = m.zeroth;
  if (m.zeroth != 0.0) {
    p.center_of_mass_mm = m.centroid();
    p.inertia_g_mm2 = m.inertia_about_centroid();
  }
  return p;
}

MassProperties mass_properties(const Moments& volume_moments, double density_g_cm3) {
  // g/cm³ → g/mm³
  MassProperties p = mass_properties_of_mass((density_g_cm3 / 1000.0) * volume_moments);
  p.volume_mm3 = volume_moments.zeroth;
  return p;
}

}  // namespace rolypoly::mass
