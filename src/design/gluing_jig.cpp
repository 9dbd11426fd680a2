#include "design/gluing_jig.h"

#include <clipper.hpp>

#include <cmath>
#include <numbers>

#include "mesh/plane_cut.h"
#include "mesh/triangulate_polygon.h"

namespace rolypoly::design {
namespace {

// Clipper works in integers: 0.1 µm steps.
constexpr double kScale = 1e4;
constexpr int kCircleSegments = 180;

ClipperLib::Path to_path(const std::vector<Vec2>& loop) {
  ClipperLib::Path p;
  for (const Vec2& v : loop)
    p.emplace_back(static_cast<ClipperLib::cInt>(std::llround(v.x() * kScale)),
                   static_cast<ClipperLib::cInt>(std::llround(v.y() * kScale)));
  return p;
}

std::vector<Vec2> to_loop(const ClipperLib::Path& p) {
  std::vector<Vec2> loop;
  for (const ClipperLib::IntPoint& q : p) loop.emplace_back(q.X / kScale, q.Y / kScale);
  return loop;
}

std::vector<Vec2> circle(double radius, int segments) {
  std::vector<Vec2> pts;
  for (int i = 0; i < segments; ++i) {
    const double t = 2 * std::numbers::pi * i / segments;
    pts.emplace_back(radius * std::cos(t), radius * std::sin(t));
  }
  return pts;
}

// U's foot as the jig must let it through: the union of U's sections over the plate's
// thickness, grown by the clearance, its islands' outer outlines only, inside the rim.
Result<std::vector<std::vector<Vec2>>> foot_outlines(const mesh::TriangleMesh& upper_toy,
                                                     double interface_z, const JigOptions& o,
                                                     double rim_radius) {
  ClipperLib::Paths sections;
  constexpr int kLevels = 5;
  for (int i = 0; i < kLevels; ++i) {
    const double z = interface_z + 1e-4 + (o.plate_mm - 1e-4) * i / (kLevels - 1);
    Result<std::vector<std::vector<Vec2>>> loops = mesh::plane_section(upper_toy, z);
    if (!loops) return loops.error();
    for (const auto& l : *loops)
      if (l.size() >= 3) sections.push_back(to_path(l));
  }
  if (sections.empty())
    return make_error(ErrorCode::kInvalidMesh, "U has no section just above its cut face");
  ClipperLib::Paths merged;
  ClipperLib::Clipper u;
  u.AddPaths(sections, ClipperLib::ptSubject, true);
  u.Execute(ClipperLib::ctUnion, merged, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  ClipperLib::Paths grown;
  ClipperLib::ClipperOffset offset;
  offset.AddPaths(merged, ClipperLib::jtRound, ClipperLib::etClosedPolygon);
  offset.ArcTolerance = 0.02 * kScale;
  offset.Execute(grown, o.clearance_mm * kScale);
  // The cut-out stays inside the skirt's ring, so the jig is one piece.
  ClipperLib::Paths inside;
  ClipperLib::Clipper clip;
  clip.AddPaths(grown, ClipperLib::ptSubject, true);
  clip.AddPath(to_path(circle(rim_radius - 0.05, kCircleSegments)), ClipperLib::ptClip, true);
  clip.Execute(ClipperLib::ctIntersection, inside, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  std::vector<std::vector<Vec2>> outlines;
  for (ClipperLib::Path& p : inside) {
    if (!ClipperLib::Orientation(p)) continue;  // a hole in U's foot: the jig keeps no island
    ClipperLib::CleanPolygon(p, 0.005 * kScale);
    if (p.size() >= 3) outlines.push_back(to_loop(p));
  }
  if (outlines.empty())
    return make_error(ErrorCode::kInvalidMesh, "U's foot has no outline inside the base's rim");
  return outlines;
}

// Appends a ring of vertices at height z; returns the first index.
std::uint32_t add_ring(mesh::TriangleMesh& m, const std::vector<Vec2>& loop, double z) {
  const auto first = static_cast<std::uint32_t>(m.vertices.size());
  for (const Vec2& p : loop) m.vertices.emplace_back(p.x(), p.y(), z);
  return first;
}

// The wall between two rings of equal size (lower, upper), facing outward for a
// counter-clockwise loop.
void add_wall(mesh::TriangleMesh& m, std::uint32_t lower, std::uint32_t upper, std::size_t n,
              bool outward) {
  for (std::size_t i = 0; i < n; ++i) {
    const auto j = static_cast<std::uint32_t>((i + 1) % n);
    const auto k = static_cast<std::uint32_t>(i);
    if (outward) {
      m.triangles.push_back({lower + k, lower + j, upper + j});
      m.triangles.push_back({lower + k, upper + j, upper + k});
    } else {
      m.triangles.push_back({lower + k, upper + j, lower + j});
      m.triangles.push_back({lower + k, upper + k, upper + j});
    }
  }
}

mesh::PlanarLoop planar(const std::vector<Vec2>& loop, std::uint32_t first) {
  mesh::PlanarLoop p;
  p.points = loop;
  for (std::size_t i = 0; i < loop.size(); ++i)
    p.ids.push_back(first + static_cast<std::uint32_t>(i));
  return p;
}

// A face from triangulated loops, up (counter-clockwise) or down.
Status add_face(mesh::TriangleMesh& m, const std::vector<mesh::PlanarLoop>& loops, bool up) {
  Result<std::vector<std::array<std::uint32_t, 3>>> tris = mesh::triangulate_loops(loops);
  if (!tris) return tris.error();
  for (const auto& t : *tris)
    m.triangles.push_back(up ? mesh::Triangle{t[0], t[1], t[2]} : mesh::Triangle{t[0], t[2], t[1]});
  return ok_status();
}

}  // namespace

Result<GluingJig> gluing_jig(const mesh::TriangleMesh& upper_toy, const BaseShape& shape,
                             const JigOptions& o) {
  const double h = shape.height_mm();
  const double inner = shape.radius_mm + o.clearance_mm;
  const double outer = inner + o.wall_mm;
  Result<std::vector<std::vector<Vec2>>> holes = foot_outlines(upper_toy, h, o, shape.radius_mm);
  if (!holes) return holes.error();

  // Built in the toy frame (plate from h to h + plate, skirt down to h − skirt), then turned.
  mesh::TriangleMesh m;
  const std::vector<Vec2> outer_loop = circle(outer, kCircleSegments);
  const std::vector<Vec2> inner_loop = circle(inner, kCircleSegments);
  const double z_top = h + o.plate_mm, z_skirt = h - o.skirt_mm;
  const std::uint32_t outer_top = add_ring(m, outer_loop, z_top);
  const std::uint32_t outer_low = add_ring(m, outer_loop, z_skirt);
  const std::uint32_t inner_low = add_ring(m, inner_loop, z_skirt);
  const std::uint32_t inner_top = add_ring(m, inner_loop, h);
  add_wall(m, outer_low, outer_top, outer_loop.size(), true);
  add_wall(m, inner_low, inner_top, inner_loop.size(), false);
  // The skirt's foot: the ring between the circles at z_skirt, facing down.
  if (Status s = add_face(m, {planar(outer_loop, outer_low), planar(inner_loop, inner_low)}, false);
      !s)
    return s.error();
  std::vector<mesh::PlanarLoop> top = {planar(outer_loop, outer_top)};
  std::vector<mesh::PlanarLoop> under = {planar(inner_loop, inner_top)};
  for (const std::vector<Vec2>& hole : *holes) {
    const std::uint32_t low = add_ring(m, hole, h), high = add_ring(m, hole, z_top);
    add_wall(m, low, high, hole.size(), false);  // the cut-out's wall faces into the cut-out
    top.push_back(planar(hole, high));
    under.push_back(planar(hole, low));
  }
  if (Status s = add_face(m, top, true); !s) return s.error();
  if (Status s = add_face(m, under, false); !s) return s.error();

  // Print orientation: a half turn about x puts the plate's top face on the bed.
  for (Vec3& v : m.vertices) v = Vec3(v.x(), -v.y(), z_top - v.z());
  GluingJig jig;
  jig.mesh = std::move(m);
  jig.cutouts = holes->size();
  jig.outer_radius_mm = outer;
  jig.play_mm = 2 * o.clearance_mm;
  return jig;
}

}  // namespace rolypoly::design
