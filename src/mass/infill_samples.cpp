#include "mass/infill_samples.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "surface_distance.h"

namespace rolypoly::mass {
namespace {

struct Crossing {
  std::uint32_t column;
  double z;
  int sign;  // +1 entering the solid going up (surface faces down), −1 leaving
};

}  // namespace

InfillSamples sample_infill(const mesh::TriangleMesh& solid, const Vec3& anchor, double s,
                            const ShellThickness& shell, const ProgressFn& progress) {
  assert(s > 0 && s <= shell.wall_mm + 1e-12);
  InfillSamples out;
  out.spacing_mm = s;
  if (solid.empty()) return out;
  const mesh::BoundingBox box = mesh::bounding_box(solid);
  // Lattice points sit at anchor + (n + ½)s. A tiny irrational offset in x and y keeps
  // the vertical rays off mesh edges and vertices, so every crossing is counted once.
  const double jitter = s * 1e-6 * std::sqrt(2.0);
  const int i0 = static_cast<int>(std::floor((box.min.x() - anchor.x()) / s)) - 1;
  const int j0 = static_cast<int>(std::floor((box.min.y() - anchor.y()) / s)) - 1;
  const int k0 = static_cast<int>(std::floor((box.min.z() - anchor.z()) / s)) - 1;
  const int nx = static_cast<int>(std::ceil((box.max.x() - anchor.x()) / s)) + 1 - i0;
  const int ny = static_cast<int>(std::ceil((box.max.y() - anchor.y()) / s)) + 1 - j0;
  auto col_x = [&](int i) { return anchor.x() + (i0 + i + 0.5) * s + jitter; };
  auto col_y = [&](int j) { return anchor.y() + (j0 + j + 0.5) * s + jitter * 0.5; };

  std::vector<Crossing> crossings;
  for (const mesh::Triangle& t : solid.triangles) {
    const Vec3& a = solid.vertices[t[0]];
    const Vec3& b = solid.vertices[t[1]];
    const Vec3& c = solid.vertices[t[2]];
    const double area2 = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (area2 == 0) continue;
    const double xmin = std::min({a.x(), b.x(), c.x()}), xmax = std::max({a.x(), b.x(), c.x()});
    const double ymin = std::min({a.y(), b.y(), c.y()}), ymax = std::max({a.y(), b.y(), c.y()});
    const int ia =
        std::max(0, static_cast<int>(std::ceil((xmin - anchor.x() - jitter) / s - 0.5)) - i0);
    const int ib =
        std::min(nx - 1, static_cast<int>(std::floor((xmax - anchor.x() - jitter) / s - 0.5)) - i0);
    const int ja =
        std::max(0, static_cast<int>(std::ceil((ymin - anchor.y() - 0.5 * jitter) / s - 0.5)) - j0);
    const int jb = std::min(
        ny - 1, static_cast<int>(std::floor((ymax - anchor.y() - 0.5 * jitter) / s - 0.5)) - j0);
    for (int j = ja; j <= jb; ++j)
      for (int i = ia; i <= ib; ++i) {
        const double px = col_x(i), py = col_y(j);
        // Barycentric coordinates in the projected triangle.
        const double w0 = (b.x() - px) * (c.y() - py) - (b.y() - py) * (c.x() - px);
        const double w1 = (c.x() - px) * (a.y() - py) - (c.y() - py) * (a.x() - px);
        const double w2 = (a.x() - px) * (b.y() - py) - (a.y() - py) * (b.x() - px);
        const bool inside =
            area2 > 0 ? (w0 >= 0 && w1 >= 0 && w2 >= 0) : (w0 <= 0 && w1 <= 0 && w2 <= 0);
        if (!inside) continue;
        const double z = (w0 * a.z() + w1 * b.z() + w2 * c.z()) / area2;
        crossings.push_back({static_cast<std::uint32_t>(j * nx + i), z, area2 > 0 ? -1 : +1});
      }
  }
  std::sort(crossings.begin(), crossings.end(), [](const Crossing& p, const Crossing& q) {
    return p.column != q.column ? p.column < q.column : p.z < q.z;
  });

  const SurfaceDistance distance(solid);
  const double wall2 = shell.wall_mm * shell.wall_mm;
  // Bricks of 16³, 8³, 4³ and 2³ lattice points: one query at a brick's centre decides
  // every point of the brick when the surface is farther than wall + the brick's
  // half-diagonal (all infill: the brick lies on one side of the surface, and the
  // candidates are inside) or nearer than wall − half-diagonal (all shell). Only points
  // near the shell's inner boundary need their own query.
  const int nz = static_cast<int>(std::ceil((box.max.z() - anchor.z()) / s)) + 1 - k0;
  struct BrickLevel {
    int size, bx, by, bz;
    double radius;
    std::vector<signed char> state;  // −1 unknown, 0 undecided, 1 all infill, 2 all shell
  };
  std::vector<BrickLevel> levels;
  for (int size : {16, 8, 4, 2}) {
    BrickLevel l{size, nx / size + 1, ny / size + 1, nz / size + 1, 0.5 * std::sqrt(3.0) * size * s,
                 {}};
    l.state.assign(static_cast<std::size_t>(l.bx) * l.by * l.bz, -1);
    levels.push_back(std::move(l));
  }
  // 1: infill, 0: shell, −1: not decided by any brick.
  auto brick_verdict = [&](int i, int j, int k) -> int {
    for (BrickLevel& l : levels) {
      const int ib = i / l.size, jb = j / l.size, kb = std::clamp((k - k0) / l.size, 0, l.bz - 1);
      signed char& state = l.state[(static_cast<std::size_t>(kb) * l.by + jb) * l.bx + ib];
      if (state < 0) {
        const double half = 0.5 * (l.size - 1) * s;
        const Vec3 c(col_x(ib * l.size) + half, col_y(jb * l.size) + half,
                     anchor.z() + (k0 + kb * l.size + 0.5) * s + half);
        const double d = std::sqrt(distance.squared_distance(c));
        state = d - l.radius >= shell.wall_mm ? 1 : (d + l.radius < shell.wall_mm ? 2 : 0);
      }
      if (state == 1) return 1;
      if (state == 2) return 0;
    }
    return -1;
  };
  std::size_t done = 0;
  for (std::size_t begin = 0; begin < crossings.size();) {
    std::size_t end = begin;
    while (end < crossings.size() && crossings[end].column == crossings[begin].column) ++end;
    const std::uint32_t column = crossings[begin].column;
    const double px = col_x(static_cast<int>(column % nx)),
                 py = col_y(static_cast<int>(column / nx));
    int winding = 0;
    double enter = 0;
    for (std::size_t c = begin; c < end; ++c) {
      const int before = winding;
      winding += crossings[c].sign;
      if (before <= 0 && winding > 0) enter = crossings[c].z;
      if (before > 0 && winding <= 0) {
        const double lo = enter + shell.bottom_mm, hi = crossings[c].z - shell.top_mm;
        const int ka = static_cast<int>(std::ceil((lo - anchor.z()) / s - 0.5));
        const int kb = static_cast<int>(std::floor((hi - anchor.z()) / s - 0.5));
        // Distance is 1-Lipschitz: a point at distance d from the surface vouches for
        // every point within d − wall of it, so deep interiors need few queries.
        double vouched_up_to = -std::numeric_limits<double>::infinity();
        for (int k = std::max(ka, k0); k <= kb; ++k) {
          const Vec3 p(px, py, anchor.z() + (k + 0.5) * s);
          if (p.z() <= vouched_up_to) {
            out.centers.push_back(p);
            continue;
          }
          const int verdict =
              brick_verdict(static_cast<int>(column % nx), static_cast<int>(column / nx), k);
          if (verdict == 1) out.centers.push_back(p);
          if (verdict >= 0) continue;
          const double d2 = distance.squared_distance(p);
          if (d2 >= wall2) {
            out.centers.push_back(p);
            vouched_up_to = p.z() + std::sqrt(d2) - shell.wall_mm;
          }
        }
      }
    }
    begin = end;
    if (++done % 256 == 0)
      report_progress(progress, "infill regions", static_cast<double>(begin) / crossings.size());
  }
  report_progress(progress, "infill regions", 1.0);
  return out;
}

Moments cube_moments(const Vec3& c, double side) {
  const double v = side * side * side;
  Moments m;
  m.zeroth = v;
  m.first = v * c;
  m.second = v * (c * c.transpose() + (side * side / 12.0) * Mat3::Identity());
  return m;
}

std::vector<Moments> bin_samples(const InfillSamples& samples, const Grid& g) {
  std::vector<Moments> cells(g.size());
  for (const Vec3& c : samples.centers) {
    const Vec3 q = (c - g.origin) / g.cell_mm;
    const int i = std::clamp(static_cast<int>(std::floor(q.x())), 0, g.nx - 1);
    const int j = std::clamp(static_cast<int>(std::floor(q.y())), 0, g.ny - 1);
    const int k = std::clamp(static_cast<int>(std::floor(q.z())), 0, g.nz - 1);
    cells[g.index(i, j, k)] += cube_moments(c, samples.spacing_mm);
  }
  return cells;
}

}  // namespace rolypoly::mass
