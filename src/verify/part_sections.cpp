#include "verify/part_sections.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

namespace rolypoly::verify {
namespace {

// Nearest point of segment s to p, with its parameter along s.
Vec2 closest_on(const Segment2& s, const Vec2& p, double* t_out) {
  const Vec2 d = s.b - s.a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - s.a).dot(d) / l2, 0.0, 1.0) : 0.0;
  *t_out = t;
  return s.a + t * d;
}

Vec2 outward_normal(const Segment2& s) {
  const Vec2 d = s.b - s.a;
  const double l = d.norm();
  return l > 0 ? Vec2(d.y() / l, -d.x() / l) : Vec2::Zero();
}

}  // namespace

MeshSlicer::MeshSlicer(const mesh::TriangleMesh& m) : mesh_(&m) {
  if (m.triangles.empty()) return;
  min_z_ = 1e300, max_z_ = -1e300;
  for (const mesh::Triangle& t : m.triangles)
    for (std::uint32_t v : t) {
      min_z_ = std::min(min_z_, m.vertices[v].z());
      max_z_ = std::max(max_z_, m.vertices[v].z());
    }
  const auto n = static_cast<std::size_t>((max_z_ - min_z_) / kBucketMm) + 1;
  buckets_.resize(n);
  for (std::uint32_t i = 0; i < m.triangles.size(); ++i) {
    const mesh::Triangle& t = m.triangles[i];
    const double lo = std::min({m.vertices[t[0]].z(), m.vertices[t[1]].z(), m.vertices[t[2]].z()});
    const double hi = std::max({m.vertices[t[0]].z(), m.vertices[t[1]].z(), m.vertices[t[2]].z()});
    const auto b0 = static_cast<std::size_t>((lo - min_z_) / kBucketMm);
    const auto b1 = std::min(n - 1, static_cast<std::size_t>((hi - min_z_) / kBucketMm));
    for (std::size_t b = b0; b <= b1; ++b) buckets_[b].push_back(i);
  }
}

std::vector<Segment2> MeshSlicer::cut(double z) const {
  std::vector<Segment2> out;
  if (buckets_.empty() || z < min_z_ || z > max_z_) return out;
  const auto b = std::min(buckets_.size() - 1, static_cast<std::size_t>((z - min_z_) / kBucketMm));
  const mesh::TriangleMesh& m = *mesh_;
  for (std::uint32_t i : buckets_[b]) {
    const mesh::Triangle& t = m.triangles[i];
    std::array<Vec3, 3> v;
    std::array<bool, 3> above;
    for (int k = 0; k < 3; ++k) {
      v[k] = m.vertices[t[k]];
      above[k] = v[k].z() >= z;  // a vertex on the plane counts as above it
    }
    if (above[0] == above[1] && above[1] == above[2]) continue;
    std::array<Vec2, 2> p;
    int found = 0;
    for (int k = 0; k < 3 && found < 2; ++k) {
      const int j = (k + 1) % 3;
      if (above[k] == above[j]) continue;
      const double s = (z - v[k].z()) / (v[j].z() - v[k].z());
      p[found++] = (v[k] + s * (v[j] - v[k])).head<2>();
    }
    if (found < 2) continue;
    const Vec3 normal = (v[1] - v[0]).cross(v[2] - v[0]);
    const Vec2 along(-normal.y(), normal.x());  // ẑ × n: the contour's direction
    if ((p[1] - p[0]).dot(along) < 0) std::swap(p[0], p[1]);
    if ((p[1] - p[0]).squaredNorm() > 0) out.push_back({p[0], p[1]});
  }
  return out;
}

Section::Section(std::vector<Segment2> segments, double margin_mm, bool with_nearest)
    : segments_(std::move(segments)), margin_(margin_mm), with_nearest_(with_nearest) {
  if (segments_.empty()) return;
  Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const Segment2& s : segments_) {
    lo = lo.cwiseMin(s.a).cwiseMin(s.b);
    hi = hi.cwiseMax(s.a).cwiseMax(s.b);
    const double l = (s.b - s.a).norm();
    length_ += l;
    centroid_ += l * 0.5 * (s.a + s.b);
  }
  if (length_ > 0) centroid_ /= length_;
  const double pad = margin_mm + cell_;
  // Bounded work for absurd inputs: at most 4 M cells.
  const Vec2 size = hi - lo + Vec2::Constant(2 * pad);
  while ((size.x() / cell_ + 1) * (size.y() / cell_ + 1) > 4e6) cell_ *= 2;
  origin_ = lo - Vec2::Constant(pad);
  nx_ = static_cast<int>(size.x() / cell_) + 1;
  ny_ = static_cast<int>(size.y() / cell_) + 1;
  const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  state_.assign(cells, kOutside);
  // Cells crossed by each segment's box; cells near it (the box grown by the margin).
  // The segments of each cell only for nearest(): the largest part of the work, per cell.
  if (with_nearest_) cell_start_.assign(cells + 1, 0);
  row_start_.assign(static_cast<std::size_t>(ny_) + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::uint32_t> cell_fill, row_fill;
    if (pass == 1) {
      if (with_nearest_) {
        for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
        cell_items_.resize(cell_start_[cells]);
        cell_fill.assign(cell_start_.begin(), cell_start_.end() - 1);
      }
      for (int j = 0; j < ny_; ++j) row_start_[j + 1] += row_start_[j];
      row_items_.resize(row_start_[static_cast<std::size_t>(ny_)]);
      row_fill.assign(row_start_.begin(), row_start_.end() - 1);
    }
    for (std::uint32_t k = 0; k < segments_.size(); ++k) {
      const Segment2& s = segments_[k];
      const Vec2 a = s.a.cwiseMin(s.b), b = s.a.cwiseMax(s.b);
      for (int j = cell_y(a.y()); j <= cell_y(b.y()); ++j) {
        if (pass == 0) {
          ++row_start_[static_cast<std::size_t>(j) + 1];
        } else {
          row_items_[row_fill[static_cast<std::size_t>(j)]++] = k;
        }
        if (!with_nearest_) continue;
        for (int i = cell_x(a.x()); i <= cell_x(b.x()); ++i) {
          if (pass == 0)
            ++cell_start_[cell(i, j) + 1];
          else
            cell_items_[cell_fill[cell(i, j)]++] = k;
        }
      }
      if (pass == 0) {
        const Vec2 ga = a - Vec2::Constant(margin_mm), gb = b + Vec2::Constant(margin_mm);
        for (int j = cell_y(ga.y()); j <= cell_y(gb.y()); ++j)
          for (int i = cell_x(ga.x()); i <= cell_x(gb.x()); ++i) state_[cell(i, j)] = kNear;
      }
    }
  }
  // Cells away from the contour: inside or outside by the crossings of their row's centre line.
  std::vector<double> xs;
  for (int j = 0; j < ny_; ++j) {
    const double y = origin_.y() + (j + 0.5) * cell_;
    xs.clear();
    for (std::uint32_t n = row_start_[j]; n < row_start_[j + 1]; ++n) {
      const Segment2& s = segments_[row_items_[n]];
      if ((s.a.y() > y) != (s.b.y() > y))
        xs.push_back(s.a.x() + (y - s.a.y()) / (s.b.y() - s.a.y()) * (s.b.x() - s.a.x()));
    }
    std::sort(xs.begin(), xs.end());
    // A cell is inside when an odd number of crossings lie left of its centre: between the
    // first cells right of crossings 2m and 2m + 1 (the rest stay kOutside, or kNear).
    std::uint8_t* const row = state_.data() + cell(0, j);
    for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
      const int from = first_cell_right_of(xs[k]), to = first_cell_right_of(xs[k + 1]);
      for (int i = from; i < to; ++i)
        if (row[i] != kNear) row[i] = kInside;
    }
    if (xs.size() % 2 == 1)
      for (int i = first_cell_right_of(xs.back()); i < nx_; ++i)
        if (row[i] != kNear) row[i] = kInside;
  }
}

int Section::first_cell_right_of(double x) const {
  // The centre of cell i, computed as everywhere: origin + (i + ½) cell.
  auto centre = [&](int i) { return origin_.x() + (i + 0.5) * cell_; };
  const double guess = std::ceil((x - origin_.x()) / cell_ - 0.5);
  int i = guess <= 0 ? 0 : guess >= nx_ ? nx_ : static_cast<int>(guess);
  while (i > 0 && centre(i - 1) > x) --i;
  while (i < nx_ && !(centre(i) > x)) ++i;
  return i;
}

int Section::cell_x(double x) const {
  return std::clamp(static_cast<int>(std::floor((x - origin_.x()) / cell_)), 0, nx_ - 1);
}
int Section::cell_y(double y) const {
  return std::clamp(static_cast<int>(std::floor((y - origin_.y()) / cell_)), 0, ny_ - 1);
}

std::optional<NearestPoint> Section::nearest(const Vec2& p, double radius_mm) const {
  assert(with_nearest_ && "nearest() on a Section built without the segments of its cells");
  if (segments_.empty()) return std::nullopt;
  const int ci = static_cast<int>(std::floor((p.x() - origin_.x()) / cell_));
  const int cj = static_cast<int>(std::floor((p.y() - origin_.y()) / cell_));
  double best = 1e300, best_t = 0;
  std::uint32_t best_k = 0;
  bool any = false;
  const int rings = static_cast<int>(std::ceil(radius_mm / cell_)) + 1;
  for (int k = 0; k <= rings; ++k) {
    for (int j = cj - k; j <= cj + k; ++j) {
      if (j < 0 || j >= ny_) continue;
      const bool edge_row = j == cj - k || j == cj + k;
      for (int i = ci - k; i <= ci + k; i += edge_row ? 1 : 2 * k) {
        if (i >= 0 && i < nx_) {
          const std::size_t c = cell(i, j);
          for (std::uint32_t n = cell_start_[c]; n < cell_start_[c + 1]; ++n) {
            double t = 0;
            const std::uint32_t s = cell_items_[n];
            const double d2 = (closest_on(segments_[s], p, &t) - p).squaredNorm();
            if (d2 < best) best = d2, best_k = s, best_t = t, any = true;
          }
        }
        if (k == 0) break;
      }
    }
    // Cells of the next ring are at least k cells away.
    if (any && std::sqrt(best) <= k * cell_) break;
  }
  if (!any || std::sqrt(best) > radius_mm) return std::nullopt;
  NearestPoint np;
  const Segment2& s = segments_[best_k];
  np.distance = std::sqrt(best);
  np.point = s.a + best_t * (s.b - s.a);
  np.outward = outward_normal(s);
  if (best_t <= 0.0 || best_t >= 1.0) {
    // At a vertex: the pseudo-normal of the segments that meet there (all in its cell).
    const Vec2 v = np.point;
    const std::size_t c = cell(cell_x(v.x()), cell_y(v.y()));
    Vec2 sum = Vec2::Zero();
    for (std::uint32_t n = cell_start_[c]; n < cell_start_[c + 1]; ++n) {
      const Segment2& o = segments_[cell_items_[n]];
      if ((o.a - v).squaredNorm() < 1e-18 || (o.b - v).squaredNorm() < 1e-18)
        sum += outward_normal(o);
    }
    if (sum.squaredNorm() > 0) np.outward = sum.normalized();
  }
  np.signed_distance = (p - np.point).dot(np.outward) >= 0 ? np.distance : -np.distance;
  return np;
}

bool Section::surely_holds(const Vec2& a, const Vec2& b) const {
  if (segments_.empty()) return false;
  const double ax = (a.x() - origin_.x()) / cell_, ay = (a.y() - origin_.y()) / cell_;
  const double bx = (b.x() - origin_.x()) / cell_, by = (b.y() - origin_.y()) / cell_;
  if (!(ax >= 0 && ay >= 0 && ax < nx_ && ay < ny_ && bx >= 0 && by >= 0 && bx < nx_ && by < ny_))
    return false;
  // The cells the segment passes through, in order (Amanatides & Woo, "A fast voxel traversal
  // algorithm for ray tracing", Eurographics 1987).
  int i = static_cast<int>(ax), j = static_cast<int>(ay);
  const int bi = static_cast<int>(bx), bj = static_cast<int>(by);
  const double dx = bx - ax, dy = by - ay;
  const int si = dx > 0 ? 1 : -1, sj = dy > 0 ? 1 : -1;
  const double inf = 1e300;
  const double tdx = dx != 0 ? std::abs(1.0 / dx) : inf, tdy = dy != 0 ? std::abs(1.0 / dy) : inf;
  double tx = dx != 0 ? ((dx > 0 ? (i + 1 - ax) : (ax - i)) * tdx) : inf;
  double ty = dy != 0 ? ((dy > 0 ? (j + 1 - ay) : (ay - j)) * tdy) : inf;
  for (int steps = 0; steps <= nx_ + ny_; ++steps) {
    if (state_[cell(i, j)] != kInside) return false;
    if (i == bi && j == bj) return true;
    if (tx < ty) {
      i += si, tx += tdx;
    } else {
      j += sj, ty += tdy;
    }
    if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return false;
  }
  return false;
}

bool Section::contains(const Vec2& p, double tolerance_mm) const {
  if (segments_.empty()) return false;
  const double fx = (p.x() - origin_.x()) / cell_, fy = (p.y() - origin_.y()) / cell_;
  if (!(fx >= 0 && fy >= 0 && fx < nx_ && fy < ny_)) return false;
  const int i = static_cast<int>(fx), j = static_cast<int>(fy);
  const std::uint8_t st = state_[cell(i, j)];
  if (st != kNear) return st == kInside;
  // Near the contour: crossings of the segments of this row to the right of p.
  bool inside = false;
  for (std::uint32_t n = row_start_[j]; n < row_start_[j + 1]; ++n) {
    const Segment2& s = segments_[row_items_[n]];
    if ((s.a.y() > p.y()) == (s.b.y() > p.y())) continue;
    const double x = s.a.x() + (p.y() - s.a.y()) / (s.b.y() - s.a.y()) * (s.b.x() - s.a.x());
    if (x > p.x()) inside = !inside;
  }
  if (inside || tolerance_mm <= 0) return inside;
  for (int r = cell_y(p.y() - tolerance_mm); r <= cell_y(p.y() + tolerance_mm); ++r)
    for (std::uint32_t n = row_start_[r]; n < row_start_[r + 1]; ++n) {
      double t = 0;
      const Segment2& s = segments_[row_items_[n]];
      if ((closest_on(s, p, &t) - p).squaredNorm() <= tolerance_mm * tolerance_mm) return true;
    }
  return false;
}

}  // namespace rolypoly::verify
