#include "clipper_paths.h"

namespace rolypoly::layer_model {
namespace {

ClipperLib::Paths boolean(ClipperLib::ClipType type, const ClipperLib::Paths& a,
                          const ClipperLib::Paths* b) {
  ClipperLib::Clipper c;
  c.AddPaths(a, ClipperLib::ptSubject, true);
  if (b) c.AddPaths(*b, ClipperLib::ptClip, true);
  ClipperLib::Paths out;
  c.Execute(type, out, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  return out;
}

}  // namespace

ClipperLib::Paths union_of(const ClipperLib::Paths& a) {
  return boolean(ClipperLib::ctUnion, a, nullptr);
}

ClipperLib::Paths intersection_of(const ClipperLib::Paths& a, const ClipperLib::Paths& b) {
  if (a.empty() || b.empty()) return {};
  return boolean(ClipperLib::ctIntersection, a, &b);
}

ClipperLib::Paths difference_of(const ClipperLib::Paths& a, const ClipperLib::Paths& b) {
  if (a.empty() || b.empty()) return a;
  return boolean(ClipperLib::ctDifference, a, &b);
}

ClipperLib::Paths offset_of(const ClipperLib::Paths& a, double delta_mm, bool square) {
  if (a.empty()) return {};
  ClipperLib::ClipperOffset o(3.0, 0.01 * kUnitsPerMm);
  o.AddPaths(a, square ? ClipperLib::jtSquare : ClipperLib::jtMiter, ClipperLib::etClosedPolygon);
  ClipperLib::Paths out;
  o.Execute(out, delta_mm * kUnitsPerMm);
  return out;
}

}  // namespace rolypoly::layer_model
