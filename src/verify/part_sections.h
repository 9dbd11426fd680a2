#pragma once
// A part mesh cut by horizontal planes, as verify needs it to find the part in a G-code and to
// tell whether the nozzle is over it (docs/gcode_attribution.md): the section's contour as
// oriented segments (material on the left, from an outward-oriented mesh), the nearest
// contour point with its outward normal, and an inside test with a tolerance.

#include <cstdint>
#include <optional>
#include <vector>

#include "core/vec.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::verify {

struct Segment2 {
  Vec2 a, b;  // a → b with the material on the left
};

// The mesh's triangles bucketed by height, so that each cut only looks at those near it.
class MeshSlicer {
 public:
  explicit MeshSlicer(const mesh::TriangleMesh& mesh);
  std::vector<Segment2> cut(double z) const;
  double min_z() const { return min_z_; }
  double max_z() const { return max_z_; }

 private:
  // A cut looks at the triangles of one bucket: thinner than a layer or two, so that most of
  // them cross it (the same triangles cross whatever the bucket, in the same order).
  static constexpr double kBucketMm = 0.25;
  const mesh::TriangleMesh* mesh_;
  double min_z_ = 0.0, max_z_ = 0.0;
  std::vector<std::vector<std::uint32_t>> buckets_;
};

struct NearestPoint {
  double distance = 0.0;
  Vec2 point = Vec2::Zero();
  Vec2 outward = Vec2::Zero();   // unit normal of the contour there, away from the material
  double signed_distance = 0.0;  // negative inside
};

// One section with a grid of 0.5 mm cells over its segments: each cell is inside, outside or
// near the contour (within `margin_mm`), and knows the segments crossing it; each row of cells
// knows the segments crossing its band, for the exact inside test near the contour.
class Section {
 public:
  // Without `with_nearest` (inside tests only: contains, surely_holds), nearest() may not be
  // called; the section is then about half the work to build.
  Section(std::vector<Segment2> segments, double margin_mm, bool with_nearest = true);

  bool empty() const { return segments_.empty(); }
  // Inside, or within `tolerance_mm` (at most the margin) outside.
  bool contains(const Vec2& p, double tolerance_mm) const;
  // Whether every cell the segment crosses is inside and away from the contour (then the
  // whole segment is inside). False says nothing: test pieces of it with contains().
  bool surely_holds(const Vec2& a, const Vec2& b) const;
  // The contour point nearest to p within `radius_mm`, if any.
  std::optional<NearestPoint> nearest(const Vec2& p, double radius_mm) const;
  // Length-weighted centroid of the contour and its length.
  const Vec2& contour_centroid() const { return centroid_; }
  double contour_length() const { return length_; }
  const std::vector<Segment2>& segments() const { return segments_; }

 private:
  enum : std::uint8_t { kOutside = 0, kInside = 1, kNear = 2 };
  int cell_x(double x) const;
  // The first cell of a row whose centre lies right of x (nx_ when none).
  int first_cell_right_of(double x) const;
  int cell_y(double y) const;
  std::size_t cell(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(i);
  }

  std::vector<Segment2> segments_;
  double margin_ = 0.0;
  bool with_nearest_ = true;
  Vec2 origin_ = Vec2::Zero();
  int nx_ = 0, ny_ = 0;
  double cell_ = 0.5;
  std::vector<std::uint8_t> state_;
  std::vector<std::uint32_t> cell_start_, cell_items_;  // CSR: segments crossing each cell
  std::vector<std::uint32_t> row_start_, row_items_;    // CSR: segments crossing each row band
  Vec2 centroid_ = Vec2::Zero();
  double length_ = 0.0;
};

}  // namespace rolypoly::verify
