#include "mesh/self_intersections.h"

#include "hash_mix.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cmath>
#include <thread>
#include <unordered_map>

namespace rolypoly::mesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

Point to_point(const Vec3& p) { return Point(p.x(), p.y(), p.z()); }

// A triangle's box in float, rounded outward so that it still holds the triangle: half
// the size of a box of doubles, so the sweep's sorts move less memory.
class TriangleBox {
 public:
  using NT = float;
  using ID = std::uint32_t;

  TriangleBox(const Vec3& a, const Vec3& b, const Vec3& c, std::uint32_t id) : id_(id) {
    for (int d = 0; d < 3; ++d) {
      lo_[d] = down(std::min({a[d], b[d], c[d]}));
      hi_[d] = up(std::max({a[d], b[d], c[d]}));
    }
  }
  static int dimension() { return 3; }
  float min_coord(int d) const { return lo_[d]; }
  float max_coord(int d) const { return hi_[d]; }
  std::uint32_t id() const { return id_; }

 private:
  static float down(double x) {
    float f = static_cast<float>(x);
    return static_cast<double>(f) > x ? std::nextafter(f, -INFINITY) : f;
  }
  static float up(double x) {
    float f = static_cast<float>(x);
    return static_cast<double>(f) < x ? std::nextafter(f, INFINITY) : f;
  }

  float lo_[3];
  float hi_[3];
  std::uint32_t id_;
};

// Vertices around which no two triangles can intersect: the triangles form one closed fan
// whose projection along a coordinate axis has every triangle strictly counter-clockwise
// (exact 2D orientation) and winds once around the vertex. The projection is then one-to-one
// on the fan, so two of its triangles meet only in the vertex or the edge they share. On a
// smooth surface this clears nearly every vertex, and with it nearly every adjacent pair.
std::vector<std::uint8_t> clear_stars(const std::vector<Point>& points,
                                      const std::vector<Triangle>& triangles) {
  constexpr std::uint32_t kMaxFan = 32;  // larger fans are left to the pair tests
  const std::size_t nv = points.size();
  std::vector<std::uint32_t> begin(nv + 1, 0);
  for (const Triangle& t : triangles)
    for (const std::uint32_t v : t) ++begin[v + 1];
  for (std::size_t v = 0; v < nv; ++v) begin[v + 1] += begin[v];
  std::vector<std::uint32_t> corner(begin[nv]);
  std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
  for (std::uint32_t t = 0; t < triangles.size(); ++t)
    for (std::uint32_t c = 0; c < 3; ++c) corner[fill[triangles[t][c]]++] = 3 * t + c;

  std::vector<std::uint8_t> cleared(nv, 0);
  std::uint32_t us[kMaxFan], vs[kMaxFan];
  for (std::uint32_t p = 0; p < nv; ++p) {
    const std::uint32_t k = begin[p + 1] - begin[p];
    if (k < 3 || k > kMaxFan) continue;
    for (std::uint32_t i = 0; i < k; ++i) {
      const std::uint32_t c = corner[begin[p] + i];
      us[i] = triangles[c / 3][(c % 3 + 1) % 3];
      vs[i] = triangles[c / 3][(c % 3 + 2) % 3];
    }
    // One cycle: from each triangle's far corner v, exactly one triangle starts at v.
    bool cycle = true;
    std::uint32_t at = 0, steps = 0;
    do {
      std::uint32_t next = kMaxFan, starts = 0;
      for (std::uint32_t j = 0; j < k; ++j)
        if (us[j] == vs[at]) {
          next = j;
          ++starts;
        }
      if (starts != 1) cycle = false;
      at = next;
    } while (cycle && ++steps < k && at != 0);
    if (!cycle || at != 0 || steps != k) continue;

    const Vec3 o(points[p].x(), points[p].y(), points[p].z());
    Vec3 normal = Vec3::Zero();
    for (std::uint32_t i = 0; i < k; ++i) {
      const Vec3 a = Vec3(points[us[i]].x(), points[us[i]].y(), points[us[i]].z()) - o;
      const Vec3 b = Vec3(points[vs[i]].x(), points[vs[i]].y(), points[vs[i]].z()) - o;
      normal += a.cross(b);
    }
    int axis;
    normal.cwiseAbs().maxCoeff(&axis);
    if (normal[axis] == 0) continue;
    // Right-handed (i, j) for +axis; swapped for -axis, so counter-clockwise seen from
    // outside stays counter-clockwise in the plane.
    int i2 = (axis + 1) % 3, j2 = (axis + 2) % 3;
    if (normal[axis] < 0) std::swap(i2, j2);
    const auto flat = [&](std::uint32_t v) {
      return Kernel::Point_2(points[v].cartesian(i2), points[v].cartesian(j2));
    };
    const Kernel::Point_2 c2 = flat(p);
    bool positive = true;
    std::uint32_t upward = 0;
    for (std::uint32_t i = 0; i < k && positive; ++i) {
      const Kernel::Point_2 a2 = flat(us[i]), b2 = flat(vs[i]);
      positive = CGAL::orientation(c2, a2, b2) == CGAL::LEFT_TURN;
      // A counter-clockwise edge crosses the horizontal through the vertex upward only on
      // its right: the winding number is the count of upward crossings, exactly.
      upward += a2.y() < c2.y() && b2.y() >= c2.y();
    }
    cleared[p] = positive && upward == 1;
  }
  return cleared;
}

class PairTester {
 public:
  PairTester(const std::vector<Point>& points, const std::vector<Triangle>& triangles,
             const std::vector<std::uint8_t>& cleared)
      : p_(points), t_(triangles), cleared_(cleared) {}

  bool intersect(std::uint32_t ia, std::uint32_t ib) const { return intersect(t_[ia], t_[ib]); }

  bool intersect(const Triangle& a, const Triangle& b) const {
    int shared = 0, sa[3], sb[3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (a[i] == b[j]) {
          sa[shared] = i;
          sb[shared] = j;
          ++shared;
        }
    if (shared == 0) {
      return CGAL::do_intersect(Kernel::Triangle_3(p_[a[0]], p_[a[1]], p_[a[2]]),
                                Kernel::Triangle_3(p_[b[0]], p_[b[1]], p_[b[2]]));
    }
    if (shared == 1) return !cleared_[a[sa[0]]] && intersect_beyond_vertex(a, sa[0], b, sb[0]);
    if (shared == 2) {
      if (cleared_[a[sa[0]]] || cleared_[a[sa[1]]]) return false;
      // Planes through a common edge meet only along it, unless they are one plane: then
      // the triangles overlap when their third corners lie on the same side of the edge.
      const Point& p = p_[a[sa[0]]];
      const Point& q = p_[a[sa[1]]];
      const Point& r = p_[a[3 - sa[0] - sa[1]]];
      const Point& s = p_[b[3 - sb[0] - sb[1]]];
      return CGAL::coplanar(p, q, r, s) && CGAL::coplanar_orientation(p, q, r, s) == CGAL::POSITIVE;
    }
    return true;  // the same three vertices: coincident
  }

 private:
  // a and b share only corner ia of a (= corner ib of b). Their intersection is convex and
  // holds the shared vertex; if it holds more, it reaches the opposite edge of one of them
  // (the argument behind CGAL's do_faces_intersect in Polygon_mesh_processing).
  bool intersect_beyond_vertex(const Triangle& a, int ia, const Triangle& b, int ib) const {
    const Point& a0 = p_[a[0]];
    const Point& a1 = p_[a[1]];
    const Point& a2 = p_[a[2]];
    const Point& b0 = p_[b[0]];
    const Point& b1 = p_[b[1]];
    const Point& b2 = p_[b[2]];
    const Point& bu = p_[b[(ib + 1) % 3]];
    const Point& bv = p_[b[(ib + 2) % 3]];
    const Point& au = p_[a[(ia + 1) % 3]];
    const Point& av = p_[a[(ia + 2) % 3]];
    // Quick exits: b's far edge strictly on one side of a's plane, or the other way round.
    const CGAL::Orientation ou = CGAL::orientation(a0, a1, a2, bu);
    if (ou != CGAL::COPLANAR && ou == CGAL::orientation(a0, a1, a2, bv)) return false;
    const CGAL::Orientation ov = CGAL::orientation(b0, b1, b2, au);
    if (ov != CGAL::COPLANAR && ov == CGAL::orientation(b0, b1, b2, av)) return false;
    return CGAL::do_intersect(Kernel::Triangle_3(a0, a1, a2), Kernel::Segment_3(bu, bv)) ||
           CGAL::do_intersect(Kernel::Triangle_3(b0, b1, b2), Kernel::Segment_3(au, av));
  }

  const std::vector<Point>& p_;
  const std::vector<Triangle>& t_;
  const std::vector<std::uint8_t>& cleared_;
};

using detail::mix;

// Candidate pairs from a uniform grid of cells twice the median triangle's size: each box
// goes into the cells it overlaps, the cells are hashed into buckets (a counting sort), and a
// pair of overlapping boxes is reported by the one cell that holds the low corner of their
// overlap. Linear for triangles of similar size, and each bucket is read in sequence, which
// makes it several times faster than the sweep on scanned or subdivided meshes. Returns
// false, before reporting anything, when the triangles are too unevenly sized for a grid.
template <class Report>
bool for_each_grid_candidate(const std::vector<TriangleBox>& boxes,
                             const std::vector<Triangle>& triangles, std::size_t runs,
                             Report&& report) {
  constexpr std::int64_t kMaxCellsPerBox = 64;
  constexpr std::int64_t kAxisCells = std::int64_t{1} << 21;  // three fit in 64 bits
  const std::size_t n = boxes.size();
  if (n < 2) return true;

  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  std::vector<float> extent(n);
  for (std::size_t t = 0; t < n; ++t) {
    float e = 0;
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min<double>(lo[d], boxes[t].min_coord(d));
      hi[d] = std::max<double>(hi[d], boxes[t].max_coord(d));
      e = std::max(e, boxes[t].max_coord(d) - boxes[t].min_coord(d));
    }
    extent[t] = e;
  }
  std::nth_element(extent.begin(), extent.begin() + n / 2, extent.end());
  double h = 2.0 * extent[n / 2];
  for (int d = 0; d < 3; ++d)
    h = std::max(h, (hi[d] - lo[d]) / static_cast<double>(kAxisCells - 2));
  if (!(h > 0) || !std::isfinite(h)) return false;
  const double inv = 1.0 / h;
  std::int64_t last[3];
  for (int d = 0; d < 3; ++d)
    last[d] = std::min(kAxisCells - 1, static_cast<std::int64_t>((hi[d] - lo[d]) * inv) + 1);
  // Monotonic in x, so the cell of the larger of two low corners is the larger cell.
  const auto cell = [&](float x, int d) {
    // Truncation is floor here: the offset from the grid's low corner is not negative.
    const auto c = static_cast<std::int64_t>((static_cast<double>(x) - lo[d]) * inv);
    return static_cast<std::uint64_t>(std::clamp<std::int64_t>(c, 0, last[d]));
  };
  const auto pack = [](std::uint64_t x, std::uint64_t y, std::uint64_t z) {
    return x | y << 21 | z << 42;
  };

  struct Range {
    std::uint32_t lo[3], hi[3];
  };
  std::vector<Range> range(n);
  std::size_t total = 0;
  for (std::size_t t = 0; t < n; ++t) {
    std::int64_t cells = 1;
    for (int d = 0; d < 3; ++d) {
      range[t].lo[d] = static_cast<std::uint32_t>(cell(boxes[t].min_coord(d), d));
      range[t].hi[d] = static_cast<std::uint32_t>(cell(boxes[t].max_coord(d), d));
      cells *= range[t].hi[d] - range[t].lo[d] + 1;
    }
    if (cells > kMaxCellsPerBox) return false;
    total += static_cast<std::size_t>(cells);
  }
  if (total > 16 * n + 1024) return false;

  std::size_t buckets = 16;
  while (buckets < total) buckets *= 2;
  const auto for_cells = [&](const Range& r, auto&& fn) {
    for (std::uint64_t z = r.lo[2]; z <= r.hi[2]; ++z)
      for (std::uint64_t y = r.lo[1]; y <= r.hi[1]; ++y)
        for (std::uint64_t x = r.lo[0]; x <= r.hi[0]; ++x) fn(pack(x, y, z));
  };
  std::vector<std::uint32_t> begin(buckets + 1, 0);
  for (std::size_t t = 0; t < n; ++t)
    for_cells(range[t], [&](std::uint64_t key) { ++begin[(mix(key) & (buckets - 1)) + 1]; });
  std::uint64_t work = 0;
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::uint64_t k = begin[b + 1];
    work += k * (k - (k > 0)) / 2;
    begin[b + 1] += begin[b];
  }
  if (work > 64 * std::uint64_t{n} + 1'000'000) return false;

  // The box and corners travel with each entry, so a bucket is read in sequence.
  struct Entry {
    float lo[3], hi[3];
    Triangle triangle;
    std::uint32_t id;
    std::uint64_t cell;
  };
  std::vector<Entry> entries(total);
  {
    std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
    for (std::size_t t = 0; t < n; ++t) {
      const TriangleBox& b = boxes[t];
      for_cells(range[t], [&](std::uint64_t key) {
        entries[fill[mix(key) & (buckets - 1)]++] =
            Entry{{b.min_coord(0), b.min_coord(1), b.min_coord(2)},
                  {b.max_coord(0), b.max_coord(1), b.max_coord(2)},
                  triangles[b.id()],
                  b.id(),
                  key};
      });
    }
  }
  range = {};

  // The buckets in `runs` runs of about as many entries, each on a thread of its own (the
  // first on the caller's), reporting to report(run, ...).
  std::vector<std::size_t> first_bucket{0};
  for (std::size_t run = 1; run < runs; ++run) {
    std::size_t b = first_bucket.back();
    while (b < buckets && begin[b] < total * run / runs) ++b;
    first_bucket.push_back(b);
  }
  first_bucket.push_back(buckets);
  const auto test_buckets = [&](std::size_t run) {
    for (std::size_t b = first_bucket[run]; b < first_bucket[run + 1]; ++b) {
      const std::uint32_t end = begin[b + 1];
      for (std::uint32_t i = begin[b]; i < end; ++i) {
        const Entry& e = entries[i];
        for (std::uint32_t j = i + 1; j < end; ++j) {
          const Entry& f = entries[j];
          // Bitwise, not short-circuit: one hard-to-predict branch instead of seven.
          const bool apart = (f.cell != e.cell) | (e.lo[0] > f.hi[0]) | (f.lo[0] > e.hi[0]) |
                             (e.lo[1] > f.hi[1]) | (f.lo[1] > e.hi[1]) | (e.lo[2] > f.hi[2]) |
                             (f.lo[2] > e.hi[2]);
          if (apart) continue;
          // Only the cell holding the overlap's low corner reports the pair.
          if (pack(cell(std::max(e.lo[0], f.lo[0]), 0), cell(std::max(e.lo[1], f.lo[1]), 1),
                   cell(std::max(e.lo[2], f.lo[2]), 2)) != e.cell)
            continue;
          report(run, e.id, e.triangle, f.id, f.triangle);
        }
      }
    }
  };
  std::vector<std::thread> others;
  for (std::size_t run = 1; run < runs; ++run) others.emplace_back(test_buckets, run);
  test_buckets(0);
  for (std::thread& t : others) t.join();
  return true;
}

}  // namespace

bool are_collinear(const Vec3& p, const Vec3& q, const Vec3& r) {
  return CGAL::collinear(to_point(p), to_point(q), to_point(r));
}

namespace {

// The pairs found on one thread: their count, the smallest kKeptPairs, and the count of each
// pair of parts. Merged, they are what one thread finding every pair would have.
struct Found {
  std::size_t pairs = 0;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> kept;
  std::unordered_map<std::uint64_t, std::size_t> by_parts;

  void keep(const std::pair<std::uint32_t, std::uint32_t>& pair) {
    if (kept.size() == SelfIntersections::kKeptPairs && !(pair < kept.back())) return;
    kept.insert(std::upper_bound(kept.begin(), kept.end(), pair), pair);
    if (kept.size() > SelfIntersections::kKeptPairs) kept.pop_back();
  }
  void record(std::uint32_t a, std::uint32_t b, const std::vector<std::uint32_t>* part_of) {
    ++pairs;
    if (part_of) {
      const std::uint32_t pa = (*part_of)[a], pb = (*part_of)[b];
      ++by_parts[std::uint64_t{std::min(pa, pb)} << 32 | std::max(pa, pb)];
    }
    keep({std::min(a, b), std::max(a, b)});
  }
  void merge(const Found& other) {
    pairs += other.pairs;
    for (const auto& pair : other.kept) keep(pair);
    for (const auto& [key, count] : other.by_parts) by_parts[key] += count;
  }
};

}  // namespace

SelfIntersections find_self_intersections(const std::vector<Vec3>& vertices,
                                          const std::vector<Triangle>& triangles,
                                          CandidateSearch search,
                                          const std::vector<std::uint32_t>* part_of) {
  std::vector<Point> points;
  points.reserve(vertices.size());
  for (const Vec3& v : vertices) points.push_back(to_point(v));
  std::vector<TriangleBox> boxes;
  boxes.reserve(triangles.size());
  for (std::uint32_t t = 0; t < triangles.size(); ++t) {
    const Triangle& tri = triangles[t];
    boxes.emplace_back(vertices[tri[0]], vertices[tri[1]], vertices[tri[2]], t);
  }

  const std::vector<std::uint8_t> cleared = clear_stars(points, triangles);
  const PairTester tester(points, triangles, cleared);
  // The grid's pair tests on the machine's cores, for meshes large enough to pay a thread.
  const std::size_t runs =
      triangles.size() < 50000 ? 1 : std::clamp(std::thread::hardware_concurrency(), 1u, 8u);
  std::vector<Found> found(runs);
  const auto test_pair = [&](std::size_t run, std::uint32_t a, const Triangle& ta, std::uint32_t b,
                             const Triangle& tb) {
    if (tester.intersect(ta, tb)) found[run].record(a, b, part_of);
  };
  if (search != CandidateSearch::kAuto ||
      !for_each_grid_candidate(boxes, triangles, runs, test_pair)) {
    // Closed boxes: triangles that only touch must still be tested. The cutoff (below which
    // the sweep scans instead of splitting) is CGAL's choice for meshes in PMP.
    CGAL::box_self_intersection_d<CGAL::Sequential_tag>(
        boxes.begin(), boxes.end(),
        [&](const TriangleBox& x, const TriangleBox& y) {
          if (tester.intersect(x.id(), y.id())) found[0].record(x.id(), y.id(), part_of);
        },
        std::ptrdiff_t{2000});
  }
  for (std::size_t run = 1; run < runs; ++run) found[0].merge(found[run]);
  SelfIntersections out;
  out.pairs = found[0].pairs;
  out.first_pairs = std::move(found[0].kept);
  for (const auto& [key, count] : found[0].by_parts)
    out.part_pairs.push_back({static_cast<std::uint32_t>(key >> 32),
                              static_cast<std::uint32_t>(key & 0xffffffffu), count});
  std::sort(out.part_pairs.begin(), out.part_pairs.end(), [](const PartPair& x, const PartPair& y) {
    return x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  return out;
}

}  // namespace rolypoly::mesh
