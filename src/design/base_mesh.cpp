#include "design/base_mesh.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "design/upper_part.h"
#include "mesh/triangulate_polygon.h"

namespace rolypoly::design {

Result<mesh::TriangleMesh> base_mesh(const BaseShape& shape, const std::optional<PegOnBase>& peg,
                                     const BaseTessellation& tess,
                                     const std::optional<CavityInBase>& cavity) {
  assert(shape.a_per_mm > 0 && shape.radius_mm > 0);
  const double a = shape.a_per_mm, r = shape.radius_mm, h = shape.height_mm();
  const double rim_slope = std::atan(2 * a * r);
  const int rings = std::max(
      8, static_cast<int>(
             std::ceil(rim_slope / (tess.max_facet_angle_deg * std::numbers::pi / 180.0))));
  const int n = tess.slices;
  mesh::TriangleMesh m;
  m.vertices.emplace_back(0, 0, 0);
  for (int j = 1; j <= rings; ++j) {
    const double rho = j == rings ? r : std::tan(rim_slope * j / rings) / (2 * a);
    for (int i = 0; i < n; ++i) {
      const double t = 2 * std::numbers::pi * i / n;
      m.vertices.emplace_back(rho * std::cos(t), rho * std::sin(t), a * rho * rho);
    }
  }
  const auto ring = [n](int j, int i) {
    return static_cast<std::uint32_t>(1 + (j - 1) * n + (i % n));
  };
  // Outward = downward-facing on the dome.
  for (int i = 0; i < n; ++i) m.triangles.push_back({0, ring(1, i + 1), ring(1, i)});
  for (int j = 1; j < rings; ++j)
    for (int i = 0; i < n; ++i) {
      m.triangles.push_back({ring(j, i), ring(j + 1, i + 1), ring(j + 1, i)});
      m.triangles.push_back({ring(j, i), ring(j, i + 1), ring(j + 1, i + 1)});
    }

  // The flat top, with the peg's foot cut out of it when there is a peg.
  std::vector<mesh::PlanarLoop> loops(1);
  for (int i = 0; i < n; ++i) {
    loops[0].ids.push_back(ring(rings, i));
    loops[0].points.emplace_back(m.vertices[ring(rings, i)].head<2>());
  }
  std::uint32_t peg_first = 0;
  int peg_segments = 0;
  if (peg) {
    const std::vector<Vec2> circle = circle_points(peg->center_mm, peg->radius_mm, 64);
    peg_segments = static_cast<int>(circle.size());
    peg_first = static_cast<std::uint32_t>(m.vertices.size());
    mesh::PlanarLoop hole;
    for (const Vec2& p : circle) {
      hole.ids.push_back(static_cast<std::uint32_t>(m.vertices.size()));
      hole.points.push_back(p);
      m.vertices.emplace_back(p.x(), p.y(), h);
      m.vertices.emplace_back(p.x(), p.y(), h + peg->height_mm);
    }
    loops.push_back(std::move(hole));
  }
  Result<std::vector<std::array<std::uint32_t, 3>>> top = mesh::triangulate_loops(loops);
  if (!top) return top.error();
  for (const auto& t : *top) m.triangles.push_back({t[0], t[1], t[2]});  // CCW: faces up
  if (peg) {
    const auto center = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.emplace_back(peg->center_mm.x(), peg->center_mm.y(), h + peg->height_mm);
    for (int i = 0; i < peg_segments; ++i) {
      const std::uint32_t b0 = peg_first + 2 * i, t0 = b0 + 1;
      const std::uint32_t b1 = peg_first + 2 * ((i + 1) % peg_segments), t1 = b1 + 1;
      m.triangles.push_back({b0, b1, t1});
      m.triangles.push_back({b0, t1, t0});
      m.triangles.push_back({center, t0, t1});
    }
  }
  if (cavity) {
    assert(cavity->radius_mm > 0 && cavity->z0_mm < cavity->z1_mm && cavity->z1_mm < h);
    // The void's boundary faces into the void: a cylinder with every triangle reversed.
    const mesh::TriangleMesh c = cylinder_mesh(Vec2::Zero(), cavity->radius_mm, cavity->z0_mm,
                                               cavity->z1_mm, cavity->segments);
    const auto first = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), c.vertices.begin(), c.vertices.end());
    for (const auto& t : c.triangles)
      m.triangles.push_back({first + t[0], first + t[2], first + t[1]});
  }
  return m;
}

}  // namespace rolypoly::design
