#include "design/upper_part.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/core.h>

#include "mesh/plane_cut.h"

namespace rolypoly::design {
namespace {

constexpr int kSocketSegments = 64;

double distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Even-odd inside test and distance to the outlines.
struct Footprint {
  std::vector<std::vector<Vec2>> loops;

  bool contains(const Vec2& p) const {
    bool inside = false;
    for (const auto& loop : loops)
      for (std::size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++) {
        const Vec2& a = loop[i];
        const Vec2& b = loop[j];
        if ((a.y() > p.y()) != (b.y() > p.y()) &&
            p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
          inside = !inside;
      }
    return inside;
  }
  double clearance(const Vec2& p) const {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& loop : loops)
      for (std::size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++)
        d = std::min(d, distance_to_segment(p, loop[j], loop[i]));
    return contains(p) ? d : -d;
  }
};

// Where the socket fits: the axis if it has room, else the roomiest point of the
// footprint that also has room at the socket's ceiling.
std::optional<Vec2> place_socket(const Footprint& bottom, const Footprint& top, const Vec2& axis,
                                 double needed) {
  auto fits = [&](const Vec2& p) {
    return bottom.clearance(p) >= needed && top.clearance(p) >= needed;
  };
  if (fits(axis)) return axis;
  Vec2 lo(std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
  Vec2 hi = -lo;
  for (const auto& loop : bottom.loops)
    for (const Vec2& p : loop) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  const double step = std::max((hi - lo).maxCoeff() / 80.0, 0.25);
  std::optional<Vec2> best;
  double best_score = -std::numeric_limits<double>::infinity();
  for (double y = lo.y(); y <= hi.y(); y += step)
    for (double x = lo.x(); x <= hi.x(); x += step) {
      const Vec2 p(x, y);
      if (!fits(p)) continue;
      // Closest to the axis among the points with room: off-axis sockets cost balance.
      const double score = -(p - axis).norm();
      if (score > best_score) {
        best_score = score;
        best = p;
      }
    }
  return best;
}

}  // namespace

double default_cut_height_mm(double model_height_mm) {
  return std::max(0.6, 0.015 * model_height_mm);
}

std::vector<Vec2> circle_points(const Vec2& c, double radius, int segments) {
  std::vector<Vec2> pts;
  for (int i = 0; i < segments; ++i) {
    const double t = 2.0 * std::numbers::pi * i / segments;
    pts.emplace_back(c.x() + radius * std::cos(t), c.y() + radius * std::sin(t));
  }
  return pts;
}

mesh::TriangleMesh cylinder_mesh(const Vec2& c, double radius, double z0, double z1, int segments) {
  mesh::TriangleMesh m;
  for (const Vec2& p : circle_points(c, radius, segments)) {
    m.vertices.emplace_back(p.x(), p.y(), z0);
    m.vertices.emplace_back(p.x(), p.y(), z1);
  }
  const auto bottom = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.emplace_back(c.x(), c.y(), z0);
  m.vertices.emplace_back(c.x(), c.y(), z1);
  for (int i = 0; i < segments; ++i) {
    const std::uint32_t b0 = 2 * i, t0 = b0 + 1, b1 = 2 * ((i + 1) % segments), t1 = b1 + 1;
    m.triangles.push_back({b0, b1, t1});
    m.triangles.push_back({b0, t1, t0});
    m.triangles.push_back({bottom, b1, b0});
    m.triangles.push_back({bottom + 1, t0, t1});
  }
  return m;
}

Result<PreparedUpper> prepare_upper(const mesh::TriangleMesh& oriented,
                                    const UpperPartOptions& options) {
  PreparedUpper out;
  const mesh::BoundingBox box = mesh::bounding_box(oriented);
  const double model_height = box.size().z();
  out.cut_height_mm = options.cut_height_mm.value_or(default_cut_height_mm(model_height));
  if (!(out.cut_height_mm > 0) || out.cut_height_mm >= 0.8 * model_height) {
    if (!options.cut_height_mm)
      return make_error(ErrorCode::kInvalidArgument,
                        fmt::format("the model is only {:.2f} mm tall: too small to cut an "
                                    "interface into (the default cut is {:.2f} mm above its "
                                    "lowest point); check --units, or give --height",
                                    model_height, out.cut_height_mm));
    return make_error(
        ErrorCode::kInvalidArgument,
        fmt::format("--cut-height {:.2f} mm must be above 0 and below 80 % of the model's "
                    "height ({:.2f} mm)",
                    out.cut_height_mm, model_height));
  }
  const double z_cut = box.min.z() + out.cut_height_mm;

  // First cut: the footprint, its centroid (the axis) and radius.
  Result<mesh::PlaneCut> plain = mesh::cut_below(oriented, z_cut);
  if (!plain) return plain.error();
  if (!(plain->cap_area_mm2 > 1e-6))
    return make_error(
        ErrorCode::kInvalidMesh,
        fmt::format("the footprint at the cut ({:.2f} mm above the lowest point) has no area; "
                    "raise --cut-height",
                    out.cut_height_mm));
  const Vec2 axis = plain->cap_centroid_mm;
  out.footprint_area_mm2 = plain->cap_area_mm2;
  Footprint bottom;
  for (const mesh::PlanarLoop& l : plain->loops) {
    bottom.loops.push_back(l.points);
    for (const Vec2& p : l.points)
      out.footprint_radius_mm = std::max(out.footprint_radius_mm, (p - axis).norm());
  }

  std::vector<std::vector<Vec2>> holes;
  const PegOptions& po = options.peg;
  if (po.enabled) {
    Peg peg{true, Vec2::Zero(), po.radius_mm, po.height_mm, po.clearance_mm};
    const double needed = peg.socket_radius_mm() + po.wall_mm;
    Result<std::vector<std::vector<Vec2>>> ceiling =
        mesh::plane_section(oriented, z_cut + peg.socket_depth_mm() + po.wall_mm);
    std::optional<Vec2> where;
    if (ceiling) where = place_socket(bottom, Footprint{*ceiling}, axis, needed);
    if (where) {
      peg.center_mm = *where - axis;
      out.peg = peg;
      holes.push_back(circle_points(*where, peg.socket_radius_mm(), kSocketSegments));
      if ((*where - axis).norm() > 1e-9)
        out.notes.push_back(
            fmt::format("alignment peg placed {:.2f} mm off the axis, where the footprint has room",
                        (*where - axis).norm()));
    } else {
      out.notes.push_back(
          fmt::format("no alignment peg: the footprint has no spot {:.1f} mm from its edge for a "
                      "{:.1f} mm socket (a higher --cut-height may give one); the printed jig "
                      "places U instead",
                      needed, 2 * peg.socket_radius_mm()));
    }
  }

  Result<mesh::PlaneCut> cut = mesh::cut_below(oriented, z_cut, holes);
  if (!cut) return cut.error();
  mesh::TriangleMesh u = std::move(cut->upper);
  if (out.peg.present) {
    // The socket: a wall facing into the cavity and a ceiling facing down.
    const Peg& peg = out.peg;
    const std::vector<Vec2> ring = holes.front();
    const double z0 = cut->z_mm, z1 = cut->z_mm + peg.socket_depth_mm();
    const auto first = static_cast<std::uint32_t>(u.vertices.size());
    for (const Vec2& p : ring) {
      u.vertices.emplace_back(p.x(), p.y(), z0);
      u.vertices.emplace_back(p.x(), p.y(), z1);
    }
    const auto center = static_cast<std::uint32_t>(u.vertices.size());
    u.vertices.emplace_back(peg.center_mm.x() + axis.x(), peg.center_mm.y() + axis.y(), z1);
    const int n = static_cast<int>(ring.size());
    for (int i = 0; i < n; ++i) {
      const std::uint32_t b0 = first + 2 * i, t0 = b0 + 1, b1 = first + 2 * ((i + 1) % n),
                          t1 = b1 + 1;
      u.triangles.push_back({b0, t1, b1});
      u.triangles.push_back({b0, t0, t1});
      u.triangles.push_back({center, t1, t0});
    }
  }
  out.offset_mm = Vec3(-axis.x(), -axis.y(), -cut->z_mm);
  for (Vec3& p : u.vertices) p += out.offset_mm;
  out.height_mm = box.max.z() - cut->z_mm;
  out.mesh = std::move(u);
  return out;
}

}  // namespace rolypoly::design
