// The print model against the real slicers: a toy designed without the slicer loop and
// sliced as designed weighs what design.json says, with its centre of mass where design.json
// puts it, as the tests' own G-code analysis measures it (support/gcode_reference.h: its own
// reader, registration and attribution by nozzle position, no code of src/gcode or
// src/verify).

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "support/gcode_reference.h"
#include "support/run_command.h"
#include "verify/verify.h"

namespace rolypoly::layer_model {
namespace {

const std::string kCli = ROLYPOLY_CLI_PATH;
const std::string kProfiles = std::string(ROLYPOLY_SOURCE_DIR) + "/profiles";
const std::string kMeshes = std::string(ROLYPOLY_TEST_DATA_DIR) + "/mesh";

// The targets for PrusaSlicer (measured 2026-12-25: mass +0.1 to +0.6 %, height 0.04
// to 0.13 mm, sideways 0.006 to 0.009 mm). CuraEngine's designs keep the 3D shell (measured
// −0.1 % and 0.14 mm sideways): not yet the sideways target.
constexpr double kMassFraction = 0.01;
constexpr double kHeightMm = 0.2;
constexpr double kSidewaysMm = 0.05;
constexpr double kCuraSidewaysMm = 0.2;

struct Case {
  std::string mesh;
  double height_mm;
  std::string slicer;  // "prusa-slicer" or "cura-engine"
};

void expect_sliced_as_designed(const Case& c) {
  const std::string program = c.slicer == "prusa-slicer" ? "prusa-slicer" : "CuraEngine";
  if (!test::have_program(program)) GTEST_SKIP() << program << " is not installed";
  test::TempDir dir;
  const std::string folder = dir.file("toy");
  std::vector<std::string> design = {kCli,
                                     "design",
                                     kMeshes + "/" + c.mesh,
                                     "--up",
                                     "+y",
                                     "--height",
                                     std::to_string(c.height_mm),
                                     "-o",
                                     folder,
                                     "--profiles",
                                     kProfiles,
                                     "-q"};
  if (c.slicer == "cura-engine")
    design.insert(design.end(), {"--print", "cura_standard_0.2mm", "--density-profile",
                                 "curaengine_gyroid_0.4n_0.2l"});
  test::CommandResult d = test::run_command(design);
  ASSERT_EQ(d.exit_code, 0) << d.err;
  const std::string gcode = dir.file("toy.gcode");
  test::CommandResult s =
      c.slicer == "prusa-slicer"
          ? test::run_command({"prusa-slicer", "--export-gcode", "--dont-arrange", "-o", gcode,
                               folder + "/toy.3mf"})
          : test::run_command(
                {kCli, "slice", folder, "--slicer", "cura-engine", "-o", gcode, "-q"});
  ASSERT_EQ(s.exit_code, 0) << s.err;

  Result<verify::Design> designed = verify::load_design(folder + "/design.json");
  ASSERT_TRUE(designed) << designed.error().describe();
  // design.json says which model made U.
  EXPECT_EQ(designed->record.settings.shell_rules,
            c.slicer == "prusa-slicer" ? "prusa-slicer layers" : "3d shell");
  Result<std::vector<test::ReferencePartSpec>> parts = test::reference_parts_of_design(folder);
  ASSERT_TRUE(parts) << parts.error().describe();
  test::ReferenceOptions o;
  if (c.slicer == "cura-engine") o.filament_diameter_mm = 1.75;  // rolypoly slice's filament
  Result<test::ReferenceAnalysis> ref = test::analyse_gcode_reference(gcode, *parts, o);
  ASSERT_TRUE(ref) << ref.error().describe();

  const double mass = designed->record.result.check.whole.mass_g;
  const Vec3 com = designed->record.result.check.whole.center_of_mass_mm;
  std::printf(
      "  %s at %g mm, %s: designed %.3f g at (%.3f, %.3f, %.3f) mm; sliced %.3f g at "
      "(%.3f, %.3f, %.3f) mm (U %.3f g, L %.3f g)\n",
      c.mesh.c_str(), c.height_mm, c.slicer.c_str(), mass, com.x(), com.y(), com.z(),
      ref->toy_mass_g, ref->toy_com_mm.x(), ref->toy_com_mm.y(), ref->toy_com_mm.z(),
      ref->part("upper")->mass_g, ref->part("base")->mass_g);
  EXPECT_NEAR(ref->toy_mass_g, mass, kMassFraction * mass);
  EXPECT_NEAR(ref->toy_com_mm.z(), com.z(), kHeightMm);
  EXPECT_LT((ref->toy_com_mm.head<2>() - com.head<2>()).norm(),
            c.slicer == "prusa-slicer" ? kSidewaysMm : kCuraSidewaysMm);
}

TEST(LayerModelSlicers, SpotAt40mmSlicedByPrusaSlicerIsTheDesignedToy) {
  expect_sliced_as_designed({"spot.stl", 40, "prusa-slicer"});
}

TEST(LayerModelSlicers, SpotAt80mmSlicedByPrusaSlicerIsTheDesignedToy) {
  expect_sliced_as_designed({"spot.stl", 80, "prusa-slicer"});
}

TEST(LayerModelSlicers, HomerAt80mmSlicedByPrusaSlicerIsTheDesignedToy) {
  expect_sliced_as_designed({"homer.stl", 80, "prusa-slicer"});
}

TEST(LayerModelSlicers, SpotAt80mmSlicedByCuraEngineIsTheDesignedToy) {
  expect_sliced_as_designed({"spot.stl", 80, "cura-engine"});
}

}  // namespace
}  // namespace rolypoly::layer_model
