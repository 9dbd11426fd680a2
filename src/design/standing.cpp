#include "design/standing.h"

#include <algorithm>
#include <limits>

#include "design/upper_part.h"
#include "mass/mass_properties.h"
#include "mesh/plane_cut.h"

namespace rolypoly::design {
namespace {

double cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain: the hull counter-clockwise, without collinear points.
std::vector<Vec2> convex_hull(std::vector<Vec2> pts) {
  std::sort(pts.begin(), pts.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (pts.size() < 3) return pts;
  std::vector<Vec2> h(2 * pts.size());
  std::size_t k = 0;
  for (const Vec2& p : pts) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p) <= 0) --k;
    h[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

// Signed distance from p to a counter-clockwise convex polygon: positive inside.
double depth_in(const std::vector<Vec2>& hull, const Vec2& p) {
  if (hull.size() < 3) return -std::numeric_limits<double>::infinity();
  double inside = std::numeric_limits<double>::infinity(), outside = 0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Vec2& a = hull[i];
    const Vec2& b = hull[(i + 1) % hull.size()];
    const Vec2 e = b - a;
    const double len = e.norm();
    if (len <= 0) continue;
    const double d = cross(a, b, p) / len;  // positive left of a→b: inside
    inside = std::min(inside, d);
    const double t = std::clamp((p - a).dot(e) / (len * len), 0.0, 1.0);
    if (d < 0) outside = std::max(outside, (p - (a + t * e)).norm());
  }
  return inside >= 0 ? inside : -outside;
}

}  // namespace

Result<Standing> standing(const mesh::TriangleMesh& oriented) {
  const mesh::BoundingBox box = mesh::bounding_box(oriented);
  const double cut = box.min.z() + default_cut_height_mm(box.size().z());
  Result<std::vector<std::vector<Vec2>>> loops = mesh::plane_section(oriented, cut);
  if (!loops) return loops.error();
  std::vector<Vec2> points;
  for (const auto& l : *loops) points.insert(points.end(), l.begin(), l.end());
  const std::vector<Vec2> hull = convex_hull(points);
  if (hull.size() < 3)
    return make_error(ErrorCode::kInvalidMesh, "the model's footprint has no area");
  const mass::Moments m = mass::solid_moments(oriented);
  if (!(m.zeroth > 0)) return make_error(ErrorCode::kInvalidMesh, "the model has no volume");
  const Vec3 c = m.first / m.zeroth;
  return Standing{depth_in(hull, c.head<2>()), c.z() - box.min.z()};
}

std::optional<UpAxis> likely_up_axis(const mesh::TriangleMesh& mesh_mm, UpAxis given) {
  auto steadiness = [&](UpAxis up) -> std::optional<double> {
    Result<OrientedMesh> o = orient_and_scale(mesh_mm, OrientOptions{1.0, up, {}, {}});
    if (!o) return std::nullopt;
    Result<Standing> s = standing(o->mesh);
    if (!s) return std::nullopt;
    return s->steadiness();
  };
  const std::optional<double> as_given = steadiness(given);
  if (!as_given || *as_given >= 0) return std::nullopt;
  std::optional<UpAxis> best;
  double best_steadiness = 0;
  for (UpAxis up :
       {UpAxis::kPosZ, UpAxis::kPosY, UpAxis::kPosX, UpAxis::kNegZ, UpAxis::kNegY, UpAxis::kNegX}) {
    if (up == given) continue;
    const std::optional<double> s = steadiness(up);
    if (s && *s > best_steadiness) {
      best_steadiness = *s;
      best = up;
    }
  }
  return best;
}

}  // namespace rolypoly::design
