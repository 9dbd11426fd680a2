#include "layer_model/printed_part.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mass/grid.h"
#include "mass/mass_properties.h"
#include "support/solids.h"

namespace rolypoly::layer_model {
namespace {

print_model::PrintProfile standard_print() {
  print_model::PrintProfile p;  // 0.45 mm lines, 0.2 mm layers, 2 perimeters, 5 top, 4 bottom
  p.line_width_mm = 0.45;
  p.layer_height_mm = 0.2;
  p.perimeters = 2;
  p.top_layers = 5;
  p.bottom_layers = 4;
  return p;
}

// PrusaSlicer's fill area of a 2-perimeter wall, by hand: the inner perimeter's centre line
// is half a line width and a spacing in (spacing = w − h(1 − π/4)); the fill area starts half
// a spacing further in, less the 25 % infill overlap of that half spacing and half the solid
// infill's spacing.
double prusa_inset_mm() {
  const double s = 0.45 - 0.2 * (1.0 - std::numbers::pi / 4.0);
  return 0.225 + s + s / 2 - 0.25 * (s / 2 + s / 2);
}

TEST(PrintedPart, ABoxPrintsFiftyLayersWhoseSolidIsTheBox) {
  const mesh::TriangleMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(20, 20, 10));
  const PrintedPart p = print_part(box, standard_print(), ShellRules::kPrusaSlicer);
  ASSERT_EQ(p.layers.size(), 50u);
  EXPECT_NEAR(p.layers[0].slice_mm, 0.1, 1e-12);
  EXPECT_NEAR(p.layers.back().top_mm, 10.0, 1e-9);
  const mass::Moments solid = solid_moments(p);
  EXPECT_NEAR(solid.zeroth, 4000.0, 1e-6);
  EXPECT_NEAR((solid.centroid() - Vec3(10, 10, 5)).norm(), 0.0, 1e-9);
  // The prisms' second moments are the box's, as the divergence theorem gives them.
  const mass::Moments exact = mass::solid_moments(box);
  EXPECT_NEAR((solid.second - exact.second).norm(), 0.0, 1e-6 * exact.second.norm());
}

TEST(PrintedPart, PrusaSlicersBoxHasSparseInfillInsideThePerimetersBetweenItsSkins) {
  const mesh::TriangleMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(20, 20, 10));
  const PrintedPart p = print_part(box, standard_print(), ShellRules::kPrusaSlicer);
  // Bottom layers 0–3 and top layers 45–49 are solid; the 41 between hold a square of sparse
  // infill inset by the perimeters.
  for (std::size_t i = 0; i < p.layers.size(); ++i)
    EXPECT_EQ(p.layers[i].sparse.empty(), i < 4 || i >= 45) << "layer " << i;
  const double side = 20.0 - 2.0 * prusa_inset_mm();
  const mass::Moments sparse = sparse_total(p);
  EXPECT_NEAR(sparse.zeroth, 41 * 0.2 * side * side, 1e-3);
  EXPECT_NEAR(sparse.centroid().z(), 0.8 + 41 * 0.2 / 2, 1e-9);
}

TEST(PrintedPart, TheSparseEdgeIsTheBoundaryOfTheSparseAreaTimesTheLayerHeight) {
  const mesh::TriangleMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(20, 20, 10));
  const PrintedPart p = print_part(box, standard_print(), ShellRules::kPrusaSlicer);
  // The 41 sparse layers' squares: a band β wide inside a square of side a has 4aβ − 4β².
  const double a = 20.0 - 2.0 * prusa_inset_mm(), b = kSparseEdgeBandMm;
  const double per_layer = 4.0 * a - 4.0 * b;
  // Four cells split the square: the walls between them are no boundary of sparse infill.
  mass::Grid grid;
  grid.origin = Vec3(0, 0, 0);
  grid.cell_mm = 10.0;
  grid.nx = grid.ny = 2;
  grid.nz = 1;
  const std::vector<mass::Moments> cells = sparse_edge_moments(p, grid);
  mass::Moments total;
  for (const mass::Moments& m : cells) {
    EXPECT_NEAR(m.zeroth, 41 * 0.2 * per_layer / 4.0, 1e-6 * per_layer);
    total += m;
  }
  EXPECT_NEAR(total.zeroth, 41 * 0.2 * per_layer, 1e-5 * per_layer);
  EXPECT_NEAR(total.centroid().x(), 10.0, 1e-9);
  EXPECT_NEAR(total.centroid().y(), 10.0, 1e-9);
}

TEST(PrintedPart, CurasBoxHasItsWallsOfWholeLineWidths) {
  const mesh::TriangleMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(20, 20, 10));
  const PrintedPart p = print_part(box, standard_print(), ShellRules::kCuraEngine);
  const double side = 20.0 - 2.0 * 2 * 0.45;
  EXPECT_NEAR(sparse_total(p).zeroth, 41 * 0.2 * side * side, 1e-3);
  EXPECT_EQ(p.rules, ShellRules::kCuraEngine);
}

TEST(PrintedPart, OverlappingShellsPrintAsTheirUnion) {
  const mesh::TriangleMesh a = test::box_mesh(Vec3(0, 0, 0), Vec3(20, 20, 10));
  const mesh::TriangleMesh b = test::box_mesh(Vec3(10, 10, 0), Vec3(30, 30, 10));
  const PrintedPart p = print_part(test::merged(a, b), standard_print(), ShellRules::kPrusaSlicer);
  EXPECT_NEAR(solid_moments(p).zeroth, (400.0 + 400.0 - 100.0) * 10.0, 1e-6);
}

TEST(PrintedPart, ASlopeGetsSolidInfillUnderItThatAStraightWallDoesNot) {
  // A step pyramid's top terraces are top surfaces: the layers under each terrace, up to
  // top_layers − 1 down, print it solid, so less of the part is sparse than in a box of the
  // same layers.
  const mesh::TriangleMesh lower = test::box_mesh(Vec3(0, 0, 0), Vec3(30, 30, 5));
  const mesh::TriangleMesh upper = test::box_mesh(Vec3(5, 5, 5), Vec3(25, 25, 10));
  const PrintedPart p =
      print_part(test::merged(lower, upper), standard_print(), ShellRules::kPrusaSlicer);
  // Layer 24 (z 4.8–5.0) is the terrace's top layer; below it layers 20–23 lie under the
  // terrace ring, which they print solid (the ring grown by 1.05 spacings), while the middle,
  // under the upper box, stays sparse.
  const double inner = 20.0 - 2.0 * prusa_inset_mm();
  const double in_terrace = sparse_total(PrintedPart{p.rules, {p.layers[22]}}).zeroth / 0.2;
  EXPECT_GT(in_terrace, 0.0);
  EXPECT_LT(in_terrace, inner * inner + 1e-6);
  // Under the middle the sparse infill goes on: layers 25–44 are the upper box's, sparse.
  EXPECT_FALSE(p.layers[30].sparse.empty());
}

TEST(PrintedPart, CellsShareTheSparseVolumeExactly) {
  const mesh::TriangleMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(20, 20, 10));
  const PrintedPart p = print_part(box, standard_print(), ShellRules::kPrusaSlicer);
  mass::Grid g;
  g.origin = Vec3(-1, -1, 0);
  g.cell_mm = 4.0;
  g.nx = g.ny = 6;
  g.nz = 3;
  mass::Moments sum;
  for (const mass::Moments& m : sparse_moments(p, g)) sum += m;
  const mass::Moments total = sparse_total(p);
  EXPECT_NEAR(sum.zeroth, total.zeroth, 1e-6 * total.zeroth);
  EXPECT_NEAR((sum.first - total.first).norm(), 0.0, 1e-6 * total.first.norm());
  EXPECT_NEAR((sum.second - total.second).norm(), 0.0, 1e-6 * total.second.norm());
}

TEST(PrintedPart, AnEmptyMeshPrintsNothing) {
  const PrintedPart p =
      print_part(mesh::TriangleMesh{}, standard_print(), ShellRules::kPrusaSlicer);
  EXPECT_TRUE(p.layers.empty());
  EXPECT_EQ(solid_moments(p).zeroth, 0.0);
}

}  // namespace
}  // namespace rolypoly::layer_model
