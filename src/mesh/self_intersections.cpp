#include "mesh/self_intersections.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cmath>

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

class PairTester {
 public:
  PairTester(const std::vector<Point>& points, const std::vector<Triangle>& triangles)
      : p_(points), t_(triangles) {}

  bool intersect(std::uint32_t ia, std::uint32_t ib) const {
    const Triangle& a = t_[ia];
    const Triangle& b = t_[ib];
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
    if (shared == 1) return intersect_beyond_vertex(a, sa[0], b, sb[0]);
    if (shared == 2) {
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
};

}  // namespace

bool are_collinear(const Vec3& p, const Vec3& q, const Vec3& r) {
  return CGAL::collinear(to_point(p), to_point(q), to_point(r));
}

SelfIntersections find_self_intersections(const std::vector<Vec3>& vertices,
                                          const std::vector<Triangle>& triangles) {
  SelfIntersections out;
  std::vector<Point> points;
  points.reserve(vertices.size());
  for (const Vec3& v : vertices) points.push_back(to_point(v));
  std::vector<TriangleBox> boxes;
  boxes.reserve(triangles.size());
  for (std::uint32_t t = 0; t < triangles.size(); ++t) {
    const Triangle& tri = triangles[t];
    boxes.emplace_back(vertices[tri[0]], vertices[tri[1]], vertices[tri[2]], t);
  }

  const PairTester tester(points, triangles);
  auto& kept = out.first_pairs;
  auto callback = [&](const TriangleBox& x, const TriangleBox& y) {
    if (!tester.intersect(x.id(), y.id())) return;
    ++out.pairs;
    const std::pair<std::uint32_t, std::uint32_t> pair(std::min(x.id(), y.id()),
                                                        std::max(x.id(), y.id()));
    if (kept.size() == SelfIntersections::kKeptPairs && !(pair < kept.back())) return;
    kept.insert(std::upper_bound(kept.begin(), kept.end(), pair), pair);
    if (kept.size() > SelfIntersections::kKeptPairs) kept.pop_back();
  };
  // Closed boxes: triangles that only touch must still be tested. The cutoff (below which
  // the sweep scans instead of splitting) is CGAL's choice for meshes in PMP.
  CGAL::box_self_intersection_d<CGAL::Sequential_tag>(boxes.begin(), boxes.end(), callback,
                                                      std::ptrdiff_t{2000});
  return out;
}

}  // namespace rolypoly::mesh
