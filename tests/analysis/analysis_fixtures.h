#pragma once
// Bare and composite paraboloid toys for the analysis tests, built from the real base mesh.

#include <optional>

#include "analysis/toy_model.h"
#include "design/base_mesh.h"
#include "mass/mass_properties.h"
#include "support/solids.h"

namespace rolypoly::analysis::test_fixtures {

inline constexpr double kPla_g_cm3 = 1.24;

// A finely tessellated bare base: its facets stall the toy by hundredths of a degree.
inline mesh::TriangleMesh fine_base(const design::BaseShape& shape, double facet_deg = 0.05,
                                    int slices = 180) {
  return *design::base_mesh(shape, std::nullopt, design::BaseTessellation{facet_deg, slices});
}

// Solid PLA paraboloid alone.
inline ToyModel bare_base(const design::BaseShape& shape, double facet_deg = 0.05,
                          int slices = 180) {
  ToyModel m;
  m.base = shape;
  const mesh::TriangleMesh base = fine_base(shape, facet_deg, slices);
  add_base_points(m, base);
  m.whole = mass::mass_properties(mass::solid_moments(base), kPla_g_cm3);
  return m;
}

// The same with the centre of mass moved (the inertia kept): a heavier or lighter U in effect.
inline ToyModel with_center_of_mass(ToyModel m, const Vec3& cm) {
  m.whole.center_of_mass_mm = cm;
  return m;
}

// Base plus a solid PLA cylinder of radius ru and height hu standing on its flat top.
inline ToyModel base_with_cylinder(const design::BaseShape& shape, double ru, double hu) {
  ToyModel m;
  m.base = shape;
  const mesh::TriangleMesh base = fine_base(shape);
  const double h = shape.height_mm();
  const mesh::TriangleMesh upper = test::cylinder_mesh(ru, h, h + hu, 256);
  add_base_points(m, base);
  add_upper_points(m, upper);
  m.whole =
      mass::mass_properties(mass::solid_moments(base) + mass::solid_moments(upper), kPla_g_cm3);
  return m;
}

}  // namespace rolypoly::analysis::test_fixtures
