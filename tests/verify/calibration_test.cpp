#include "verify/calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "print_model/profiles.h"
#include "support/run_command.h"

namespace rolypoly::verify {
namespace {

namespace fs = std::filesystem;

bool have_program(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

TEST(CalibrateCube, InteriorIsTheLayerModelsInfillArea) {
  CalibrationCube cube;  // 30 mm, 2 × 0.45 mm walls, 5 + 4 layers of 0.2 mm, PrusaSlicer
  // PrusaSlicer's fill area starts 0.225 + 1.25 spacings in (spacing 0.45 − 0.2(1 − π/4)).
  const double inset = 0.225 + 1.25 * (0.45 - 0.2 * (1 - std::numbers::pi / 4));
  EXPECT_NEAR(cube.interior_mm3(), std::pow(30 - 2 * inset, 2) * 28.2, 1e-9);
  CalibrationCube cura = cube;
  cura.rules = layer_model::ShellRules::kCuraEngine;  // inside two whole line widths
  EXPECT_NEAR(cura.interior_mm3(), 28.2 * 28.2 * 28.2, 1e-9);
  EXPECT_NEAR(cube.shell_mm3() + cube.interior_mm3(), 27000.0, 1e-9);
  EXPECT_NEAR(point_from_sparse(cube, 20, 0.2 * cube.interior_mm3()).fraction, 0.2, 1e-12);
  // A weighed cube: shell solid plus 30 % of the interior, PLA.
  const double mass_g = (cube.shell_mm3() + 0.3 * cube.interior_mm3()) * 1.24 / 1000.0;
  EXPECT_NEAR(point_from_mass(cube, 30, mass_g, 1.24).fraction, 0.3, 1e-9);
}

TEST(CalibrateCura, LineDistanceFollowsFdmprinterFormula) {
  EXPECT_DOUBLE_EQ(cura_line_distance_mm("lines", 0.4, 20), 2.0);
  EXPECT_DOUBLE_EQ(cura_line_distance_mm("gyroid", 0.4, 20), 2.0);
  EXPECT_DOUBLE_EQ(cura_line_distance_mm("grid", 0.4, 20), 4.0);
  EXPECT_DOUBLE_EQ(cura_line_distance_mm("cubic", 0.4, 20), 6.0);
  EXPECT_DOUBLE_EQ(cura_line_distance_mm("cubic", 0.4, 0), 0.0);
}

TEST(CalibrateProfile, PointsSortedFromZeroAndNonDecreasing) {
  auto p = make_profile({{40, 0, 0.41}, {20, 0, 0.22}, {30, 0, 0.21}}, "prusa-slicer", "grid", "x");
  ASSERT_TRUE(p);
  ASSERT_EQ(p->points.size(), 5u);
  EXPECT_EQ(p->points[0], std::make_pair(0.0, 0.0));
  EXPECT_EQ(p->points[1].first, 20.0);
  EXPECT_NEAR(p->points[2].second, 0.2201, 1e-12);  // 30 % measured below 20 %: held
  EXPECT_EQ(p->points[4], std::make_pair(100.0, 1.0));
  const std::string text = profile_json(*p, CalibrationCube{}, {}, "note");
  auto back = print_model::parse_density(text, "x.json");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_TRUE(back->measured);
  EXPECT_EQ(back->pattern, "grid");
  EXPECT_FALSE(make_profile({}, "s", "p", "n"));
  EXPECT_FALSE(make_profile({{150, 0, 1}}, "s", "p", "n"));
}

void slice_one(const std::string& slicer, const std::string& pattern) {
  test::TempDir dir;
  const std::string out = dir.file("p.json");
  test::CommandResult r = test::run_command({ROLYPOLY_CLI_PATH, "calibrate", "--slicer", slicer,
                                             "--pattern", pattern, "--densities", "20", "--side",
                                             "20", "--work-dir", dir.path(), "-o", out, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(out);
  std::stringstream s;
  s << in.rdbuf();
  auto p = print_model::parse_density(s.str(), out);
  ASSERT_TRUE(p) << p.error().message;
  ASSERT_EQ(p->points.size(), 3u);
  EXPECT_GT(p->points[1].second, 0.12) << slicer;
  EXPECT_LT(p->points[1].second, 0.30) << slicer;
}

TEST(CalibrateSlicers, PrusaSlicerGyroidTwentyPercentIsNearTwentyPercent) {
  if (!have_program("prusa-slicer")) GTEST_SKIP() << "prusa-slicer is not installed";
  slice_one("prusa-slicer", "gyroid");
}

TEST(CalibrateSlicers, CuraEngineGridTwentyPercentIsNearTwentyPercent) {
  if (!have_program("CuraEngine")) GTEST_SKIP() << "CuraEngine is not installed";
  slice_one("cura-engine", "grid");
}

TEST(CalibrateShipped, EveryMeasuredProfileLoadsAndIsMeasured) {
  const fs::path dir = fs::path(ROLYPOLY_SOURCE_DIR) / "profiles" / "density";
  int measured = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string stem = e.path().stem().string();
    if (stem.find("_0.4n_0.2l") == std::string::npos) continue;
    auto p = print_model::load_density(e.path());
    ASSERT_TRUE(p) << e.path() << ": " << p.error().message;
    EXPECT_TRUE(p->measured) << stem;
    EXPECT_GE(p->points.size(), 5u) << stem;
    EXPECT_NEAR(p->fraction_for_nominal(20), 0.2, 0.1) << stem;
    ++measured;
  }
  EXPECT_GE(measured, 4);
}

}  // namespace
}  // namespace rolypoly::verify
