// Attribution by nozzle position (verify/attribution.h) on G-code written here, where the
// answer is known by construction: two 10 mm boxes side by side, a skirt around them, and the
// trap of PrusaSlicer's built-in defaults (the retraction that ends one object written after
// the next object's label, with the nozzle still over the first).

#include "verify/attribution.h"

#include <gtest/gtest.h>

#include <string>

#include "gcode/toolpath.h"
#include "support/solids.h"
#include "verify/verdict.h"

namespace rolypoly::verify {
namespace {

// Toy frame of both parts: a box 0…10 × 0…10 × 0…1 mm. A is placed at x 20, B at x 40.
const mesh::TriangleMesh kBox = test::box_mesh(Vec3(0, 0, 0), Vec3(10, 10, 1));

RigidTransform at_x(double x) {
  RigidTransform t;
  t.translation_mm = Vec3(x, 0, 0);
  return t;
}

double total_mm3(const gcode::ClassTotals& t) {
  double v = 0;
  for (const gcode::FeatureTotals& f : t) v += f.volume.zeroth;
  return v;
}

// One 0.2 mm layer: a skirt line at y −5, a line across A, the retraction after B's label
// while still over A, then B.
const char* kGcode =
    "M83\n"
    "G1 Z0.2 F600\n"
    ";TYPE:Skirt/Brim\n"
    "G1 X15 Y-5\nG1 X55 Y-5 E4\n"
    "; printing object A\n"
    ";TYPE:Perimeter\n"
    "G1 X22 Y5\nG1 X28 Y5 E3\n"
    "; stop printing object A\n"
    "; printing object B\n"
    "G1 E-2\n"  // retracted over A, under B's label
    "G1 X42 Y5\n"
    "G1 E2\n"  // refilled over B
    "G1 X48 Y5 E1.5\n"
    "; stop printing object B\n";

class Attribution2Boxes : public ::testing::Test {
 protected:
  void SetUp() override {
    auto path = gcode::read_toolpath_text(kGcode);
    ASSERT_TRUE(path) << path.error().describe();
    path_ = std::move(*path);
    const gcode::LayerTable layers(path_);
    std::vector<PlacedPart> parts(2);
    parts[0].mesh = &kBox;
    parts[0].toy_to_plate = at_x(20);
    parts[1].mesh = &kBox;
    parts[1].toy_to_plate = at_x(40);
    AttributionOptions o;
    o.filament_area_mm2 = 1.0;  // E is volume: the sums read directly
    att_ = attribute_toolpath(path_, layers, parts, o);
  }
  gcode::Toolpath path_;
  Attribution att_;
};

TEST_F(Attribution2Boxes, EachDepositBelongsToThePartUnderTheNozzle) {
  ASSERT_EQ(att_.parts.size(), 2u);
  EXPECT_NEAR(total_mm3(att_.parts[0].by_class), 3.0, 1e-9);
  EXPECT_NEAR(total_mm3(att_.parts[1].by_class), 1.5, 1e-9);
  // The skirt line lies on no part: excluded, with its label.
  EXPECT_NEAR(total_mm3(att_.excluded), 4.0, 1e-9);
  EXPECT_NEAR(att_.excluded_by_feature_mm3.at("Skirt/Brim"), 4.0, 1e-9);
}

TEST_F(Attribution2Boxes, TheRetractionUnderTheNextLabelIsTheFirstParts) {
  EXPECT_NEAR(att_.parts[0].retracted_mm, 2.0, 1e-9);
  EXPECT_NEAR(att_.parts[1].retracted_mm, 0.0, 1e-9);
  EXPECT_NEAR(att_.parts[1].unretracted_mm, 2.0, 1e-9);
  EXPECT_NEAR(att_.parts[0].unretracted_mm, 0.0, 1e-9);
}

TEST_F(Attribution2Boxes, CentresOfTheDepositsAreInTheToyFrameHalfALayerDown) {
  const gcode::FeatureTotals& a =
      att_.parts[0].by_class[static_cast<std::size_t>(gcode::FeatureClass::kWall)];
  ASSERT_GT(a.volume.zeroth, 0.0);
  const Vec3 c = a.volume.centroid();
  EXPECT_NEAR(c.x(), 5.0, 1e-6);  // plate x 22…28 → toy 2…8
  EXPECT_NEAR(c.y(), 5.0, 1e-6);
  EXPECT_NEAR(c.z(), 0.1, 1e-6);  // the bead's middle, under the nozzle at 0.2
}

// One line from over A across the gap to over B (x 22 → 48 at y 5, 52 pieces of 0.5 mm): each
// stretch counts where it lies, with the moments of a uniform rod of that stretch, and a region
// function splits A's share where its regions meet (toy x 5).
TEST(Attribution, ALineAcrossTwoPartsAndTheGapIsSplitWhereItLies) {
  auto path =
      gcode::read_toolpath_text("M83\nG1 Z0.2 F600\n;TYPE:Perimeter\nG1 X22 Y5\nG1 X48 Y5 E26\n");
  ASSERT_TRUE(path) << path.error().describe();
  const gcode::LayerTable layers(*path);
  std::vector<PlacedPart> parts(2);
  parts[0].mesh = &kBox;
  parts[0].toy_to_plate = at_x(20);
  parts[0].regions = 2;
  parts[0].region_of = [](const Vec3& toy) { return toy.x() < 5.0 ? 0 : 1; };
  parts[1].mesh = &kBox;
  parts[1].toy_to_plate = at_x(40);
  AttributionOptions o;
  o.filament_area_mm2 = 1.0;
  const Attribution att = attribute_toolpath(*path, layers, parts, o);
  EXPECT_NEAR(total_mm3(att.parts[0].by_class), 8.0, 1e-9);  // plate x 22…30
  EXPECT_NEAR(total_mm3(att.excluded), 10.0, 1e-9);          // 30…40
  EXPECT_NEAR(total_mm3(att.parts[1].by_class), 8.0, 1e-9);  // 40…48
  EXPECT_EQ(att.pieces, 52u);
  constexpr auto kWall = static_cast<std::size_t>(gcode::FeatureClass::kWall);
  // A rod from toy x a to b of volume V: centroid (a + b) / 2, ∫(x − c)² dV = V (b − a)² / 12.
  auto expect_rod = [](const gcode::FeatureTotals& t, double a, double b, std::size_t pieces) {
    const double v = b - a, c = 0.5 * (a + b);
    ASSERT_NEAR(t.volume.zeroth, v, 1e-9);
    EXPECT_NEAR(t.volume.first.x(), v * c, 1e-9);
    EXPECT_NEAR(t.volume.second(0, 0) - v * c * c, v * v * v / 12.0, 1e-9);
    EXPECT_NEAR(t.path_mm, v, 1e-9);
    EXPECT_EQ(t.moves, pieces);
  };
  expect_rod(att.parts[0].by_class[kWall], 2.0, 10.0, 16);
  expect_rod(att.parts[0].by_region[0][kWall], 2.0, 5.0, 6);
  expect_rod(att.parts[0].by_region[1][kWall], 5.0, 10.0, 10);
  expect_rod(att.parts[1].by_class[kWall], 0.0, 8.0, 16);
  expect_rod(att.excluded[kWall], 30.0, 40.0, 20);  // plate frame

  // A line well inside A (no piece tested on its own) is split by region all the same.
  auto inside =
      gcode::read_toolpath_text("M83\nG1 Z0.2 F600\n;TYPE:Perimeter\nG1 X21 Y5\nG1 X29 Y5 E8\n");
  ASSERT_TRUE(inside) << inside.error().describe();
  const Attribution in_a = attribute_toolpath(*inside, gcode::LayerTable(*inside), parts, o);
  expect_rod(in_a.parts[0].by_class[kWall], 1.0, 9.0, 16);
  expect_rod(in_a.parts[0].by_region[0][kWall], 1.0, 5.0, 8);
  expect_rod(in_a.parts[0].by_region[1][kWall], 5.0, 9.0, 8);
  EXPECT_NEAR(total_mm3(in_a.excluded), 0.0, 1e-12);
}

TEST(Verdict, ThreeWordsFromTheBalanceAndTheAllowedLean) {
  design::ToyCheck c;
  c.balance = design::Balance::kRightsItself;
  c.lean_deg = 1.0;
  c.off_axis_mm = 0.05;
  c.margin_mm = 2.9;
  EXPECT_EQ(judge(c, 1.5).verdict, Verdict::kRightsItself);
  EXPECT_EQ(judge(c, 0.5).verdict, Verdict::kLeans);
  const std::string line = judge(c, 0.5).line();
  for (const char* part :
       {"rights itself but leans", "lean 1.00°", "0.050 mm off the axis", "margin 2.90 mm"})
    EXPECT_NE(line.find(part), std::string::npos) << line;
  c.balance = design::Balance::kFalls;
  EXPECT_EQ(judge(c, 90.0).verdict, Verdict::kFalls);
}

}  // namespace
}  // namespace rolypoly::verify
