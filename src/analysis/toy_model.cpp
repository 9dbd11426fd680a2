#include "analysis/toy_model.h"

namespace rolypoly::analysis {

const char* to_string(ContactPart part) {
  switch (part) {
    case ContactPart::kBase:
      return "base";
    case ContactPart::kRim:
      return "rim";
    case ContactPart::kUpper:
      return "upper part";
  }
  return "?";
}

void add_base_points(ToyModel& model, const mesh::TriangleMesh& base_toy) {
  const double h = model.base.height_mm();
  const double eps = 1e-9 * std::max(1.0, h);
  for (const Vec3& p : base_toy.vertices) {
    model.points.push_back(p);
    model.part.push_back(p.z() < h - eps ? ContactPart::kBase : ContactPart::kRim);
  }
}

void add_upper_points(ToyModel& model, const mesh::TriangleMesh& upper_toy) {
  for (const Vec3& p : upper_toy.vertices) {
    model.points.push_back(p);
    model.part.push_back(ContactPart::kUpper);
  }
}

ToyModel toy_model(const design::Design& design) {
  ToyModel m;
  m.base = design.base;
  m.whole = design.check.whole;
  m.points.reserve(design.base_toy.vertices.size() + design.upper_toy.vertices.size());
  add_base_points(m, design.base_toy);
  add_upper_points(m, design.upper_toy);
  return m;
}

mass::Moments moments_of(const mass::MassProperties& p) {
  mass::Moments m;
  m.zeroth = p.mass_g;
  m.first = p.mass_g * p.center_of_mass_mm;
  // J = ∫(|q|² I − q qᵀ) dm, so ∫ q qᵀ dm = ½ tr(J) I − J.
  const Mat3 qq = 0.5 * p.inertia_g_mm2.trace() * Mat3::Identity() - p.inertia_g_mm2;
  m.second = qq + p.mass_g * p.center_of_mass_mm * p.center_of_mass_mm.transpose();
  return m;
}

}  // namespace rolypoly::analysis
