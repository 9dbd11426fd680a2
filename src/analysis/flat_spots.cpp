#include "analysis/flat_spots.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <unordered_map>

namespace rolypoly::analysis {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double stall_estimate_deg(double facet_deg, double R, double c) {
  const double gap = std::abs(R - c);
  return gap > 0 ? std::min(90.0, facet_deg * R / (2 * gap)) : 90.0;
}

}  // namespace

double stall_tilt_deg(const MeridianPolygon& p, double c) {
  double stall = 0.0;
  const Vec2 cm(0.0, c);
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const Vec2 d = p[i + 1] - p[i];
    const double len = d.norm();
    if (len <= 0 || d.x() <= 0) continue;  // past the rim: the top, not the dome
    const double tilt = std::atan2(d.y(), d.x());
    if (tilt <= 1e-12) continue;  // the bottom flat: that is upright
    // Resting on this flat, the floor runs along it; the toy stays if the vertical through
    // its centre of mass meets the flat.
    const double s = (cm - p[i]).dot(d) / len;
    if (s >= 0 && s <= len) stall = std::max(stall, tilt / kDeg);
  }
  return stall;
}

MeridianPolygon tessellated_meridian(const design::BaseShape& shape,
                                     const design::BaseTessellation& tess) {
  // The rings of design::base_mesh (base_mesh.cpp): evenly spaced in slope angle.
  const double a = shape.a_per_mm, r = shape.radius_mm;
  const double rim_slope = std::atan(2 * a * r);
  const int rings =
      std::max(8, static_cast<int>(std::ceil(rim_slope / (tess.max_facet_angle_deg * kDeg))));
  MeridianPolygon p{Vec2(0, 0)};
  for (int j = 1; j <= rings; ++j) {
    const double rho = j == rings ? r : std::tan(rim_slope * j / rings) / (2 * a);
    p.emplace_back(rho, a * rho * rho);
  }
  return p;
}

MeridianPolygon layered_meridian(const design::BaseShape& shape, double t) {
  assert(t > 0);
  const double a = shape.a_per_mm, r = shape.radius_mm, h = shape.height_mm();
  MeridianPolygon p{Vec2(0, 0)};
  for (int k = 1;; ++k) {
    const double z0 = (k - 1) * t;
    if (z0 >= h) break;
    const double rho = std::min(r, std::sqrt(k * t / a));
    p.emplace_back(rho, z0);
    if (rho >= r) break;
  }
  p.emplace_back(r, h);
  return p;
}

double max_facet_angle_deg(const mesh::TriangleMesh& m, const design::BaseShape& shape,
                           double within_deg) {
  (void)shape;
  const double cos_within = std::cos(within_deg * kDeg);
  std::vector<Vec3> normal(m.triangles.size());
  std::unordered_map<std::uint64_t, std::uint32_t> edge_owner;
  double worst = 0.0;
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    const auto& t = m.triangles[i];
    const Vec3 n = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
    const double len = n.norm();
    normal[i] = len > 0 ? Vec3(n / len) : Vec3::Zero();
    if (-normal[i].z() < cos_within) continue;  // not a dome facet near the vertex
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t u = t[e], v = t[(e + 1) % 3];
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(u, v)) << 32) | std::max(u, v);
      const auto [it, fresh] = edge_owner.try_emplace(key, static_cast<std::uint32_t>(i));
      if (fresh) continue;
      const double c = std::clamp(normal[i].dot(normal[it->second]), -1.0, 1.0);
      worst = std::max(worst, std::acos(c) / kDeg);
    }
  }
  return worst;
}

FlatSpots analyse_flat_spots(const mesh::TriangleMesh& base_toy, const design::BaseShape& shape,
                             const design::BaseTessellation& used, double c, double t,
                             double limit_deg) {
  assert(t > 0 && limit_deg > 0);
  FlatSpots f;
  const double R = design::righting_height_mm(shape);
  f.limit_deg = limit_deg;
  f.facet_angle_deg = max_facet_angle_deg(base_toy, shape);
  f.facet_stall_estimate_deg = stall_estimate_deg(f.facet_angle_deg, R, c);
  f.facet_stall_deg = stall_tilt_deg(tessellated_meridian(shape, used), c);
  f.tessellation = used;
  // Finer rings until the exact stall is under the limit, with a little to spare.
  for (int i = 0;
       i < 40 &&
       stall_tilt_deg(tessellated_meridian(shape, f.tessellation), c) >= 0.9 * limit_deg &&
       f.tessellation.max_facet_angle_deg > 0.02;
       ++i)
    f.tessellation.max_facet_angle_deg *= 0.85;
  f.facets_ok = f.facet_stall_deg < limit_deg;

  f.layer_height_mm = t;
  f.layer_flat_radius_mm = std::sqrt(t / shape.a_per_mm);
  const MeridianPolygon steps = layered_meridian(shape, t);
  if (steps.size() >= 3) {
    const Vec2 d = steps[2] - steps[1];
    f.layer_facet_angle_deg = std::atan2(d.y(), d.x()) / kDeg;
  }
  f.layer_stall_estimate_deg = stall_estimate_deg(f.layer_facet_angle_deg, R, c);
  f.layer_stall_deg = stall_tilt_deg(steps, c);
  f.layers_ok = f.layer_stall_deg < limit_deg;
  double lo = 0.0, hi = R;
  if (stall_tilt_deg(steps, hi) < limit_deg) {
    lo = hi;
  } else {
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (stall_tilt_deg(steps, mid) < limit_deg ? lo : hi) = mid;
    }
  }
  f.layer_margin_needed = 2 * shape.a_per_mm * lo;
  return f;
}

}  // namespace rolypoly::analysis
