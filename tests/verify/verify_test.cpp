// rolypoly verify on a real design sliced by the real prusa-slicer (skipped when absent).

#include "verify/verify.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "support/run_command.h"

namespace rolypoly::verify {
namespace {

namespace fs = std::filesystem;
const std::string kCli = ROLYPOLY_CLI_PATH;

using record::parse_design_record;
using test::have_program;

std::string read_text(const fs::path& p) { return test::read_text(p.string()); }

// One design of spot (40 mm tall) and its PrusaSlicer G-code, made once for the suite.
class VerifyPrusaSlicer : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!have_program("prusa-slicer")) return;
    dir_ = std::make_unique<test::TempDir>();
    const std::string spot = std::string(ROLYPOLY_SOURCE_DIR) + "/examples/spot.stl";
    const std::string folder = dir_->file("spot_toy");
    test::CommandResult d =
        test::run_command({kCli, "design", spot, "--up", "+y", "--height", "40", "-o", folder,
                           "--profiles", std::string(ROLYPOLY_SOURCE_DIR) + "/profiles", "-q"});
    if (d.exit_code != 0) return;
    gcode_ = folder + "/toy.gcode";
    test::CommandResult s = test::run_command(
        {"prusa-slicer", "--export-gcode", "--dont-arrange", "-o", gcode_, folder + "/toy.3mf"});
    if (s.exit_code != 0) gcode_.clear();
    design_ = folder + "/design.json";
  }
  static void TearDownTestSuite() { dir_.reset(); }

  void SetUp() override {
    if (!have_program("prusa-slicer")) GTEST_SKIP() << "prusa-slicer is not installed";
    ASSERT_FALSE(gcode_.empty()) << "rolypoly design or prusa-slicer failed";
  }

  static Result<Design> record() { return load_design(design_); }

  static std::unique_ptr<test::TempDir> dir_;
  static std::string gcode_, design_;
};
std::unique_ptr<test::TempDir> VerifyPrusaSlicer::dir_;
std::string VerifyPrusaSlicer::gcode_, VerifyPrusaSlicer::design_;

TEST_F(VerifyPrusaSlicer, SlicedSpotRightsItselfWithinFifteenPercentOfTheDesignedMass) {
  Result<Design> design = record();
  ASSERT_TRUE(design) << design.error().message;
  gcode::ReadOptions options;
  options.bead_below_nozzle = true;
  Result<VerifyReport> r = verify_print(gcode_, *design, options);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(r->check.rights_itself()) << design::to_string(r->check.balance);
  const double designed =
      design->record.result.check.upper.mass_g + design->record.result.check.base.mass_g;
  EXPECT_NEAR(r->check.whole.mass_g, designed, 0.15 * designed);
  EXPECT_NEAR(r->upper.mass.mass_g, design->record.result.check.upper.mass_g,
              0.15 * design->record.result.check.upper.mass_g);
  EXPECT_NEAR(r->base.mass.mass_g, design->record.result.check.base.mass_g,
              0.15 * design->record.result.check.base.mass_g);
  // Registered: L's centre of mass is on its axis at about ⅔ h... below h.
  EXPECT_NEAR(r->base.mass.center_of_mass_mm.x(), 0.0, 0.3);
  EXPECT_NEAR(r->base.mass.center_of_mass_mm.y(), 0.0, 0.3);
  EXPECT_NEAR(r->base.mass.center_of_mass_mm.z(),
              design->record.result.check.base.center_of_mass_mm.z(), 0.5);
  EXPECT_GT(r->upper.mass.center_of_mass_mm.z(), design->record.base.shape.height_mm());
  EXPECT_NEAR(r->check.whole.center_of_mass_mm.z(),
              design->record.result.check.whole.center_of_mass_mm.z(), 2.0);
  ASSERT_EQ(r->regions.size(), design->record.regions.size());
  // The big regions get sparse infill where the design put them.
  for (const RegionCheck& c : r->regions)
    if (c.predicted_mm3 > 300) {
      EXPECT_GT(c.deposited_mm3, 0.5 * c.predicted_mm3) << c.nominal_percent;
    }
  EXPECT_GT(r->extrusion.excluded_total.volume.zeroth, 0.0);  // the skirt, reported apart
}

TEST_F(VerifyPrusaSlicer, FindsThePartsWithoutAPlateEntry) {
  Result<Design> design = record();
  ASSERT_TRUE(design);
  Result<VerifyReport> with = verify_print(gcode_, *design, VerifyOptions{});
  ASSERT_TRUE(with) << with.error().describe();
  design->record.plate.reset();
  Result<VerifyReport> without = verify_print(gcode_, *design, VerifyOptions{});
  ASSERT_TRUE(without) << without.error().describe();
  EXPECT_NEAR(without->base.mass.mass_g, with->base.mass.mass_g, 1e-6 * with->base.mass.mass_g);
  EXPECT_NEAR(without->upper.mass.mass_g, with->upper.mass.mass_g, 1e-6 * with->upper.mass.mass_g);
  EXPECT_LT((without->check.whole.center_of_mass_mm - with->check.whole.center_of_mass_mm).norm(),
            0.002);
}

TEST_F(VerifyPrusaSlicer, AMoreCurvedBaseFlipsTheVerdictAndTheExitCode) {
  // The same print judged against a base of twice the curvature: R = 1/(2a) halves and
  // falls below the printed centre of mass.
  nlohmann::json doc = nlohmann::json::parse(read_text(design_));
  doc["base"]["a_per_mm"] = 2.0 * doc["base"]["a_per_mm"].get<double>();
  const fs::path flipped = fs::path(design_).parent_path() / "flipped.json";  // beside the meshes
  std::ofstream(flipped) << doc.dump();
  Result<Design> design = load_design(flipped);
  ASSERT_TRUE(design);
  Result<VerifyReport> r = verify_print(gcode_, *design, VerifyOptions{});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_FALSE(r->check.rights_itself());
  EXPECT_LT(r->check.margin_mm, 0.0);
  test::CommandResult cli =
      test::run_command({kCli, "verify", gcode_, "--design", flipped.string(), "-q"});
  EXPECT_EQ(cli.exit_code, 5) << cli.err;
  test::CommandResult ok = test::run_command(
      {kCli, "verify", gcode_, "--design", design_, "--json", "-q", "--max-lean", "30"});
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const nlohmann::json j = nlohmann::json::parse(ok.out);
  EXPECT_TRUE(j["verdict"]["rights_itself"].get<bool>());
  EXPECT_GT(j["toy"]["mass_g"].get<double>(), 0.0);
}

TEST(VerifyCuraEngine, SlicedSpotRightsItselfWithItsCentreOfMassOnTheAxis) {
  if (!have_program("CuraEngine")) GTEST_SKIP() << "CuraEngine is not installed";
  test::TempDir dir;
  const std::string folder = dir.file("spot_toy");
  test::CommandResult d =
      test::run_command({kCli, "design", std::string(ROLYPOLY_SOURCE_DIR) + "/examples/spot.stl",
                         "--up", "+y", "--height", "40", "-o", folder, "--profiles",
                         std::string(ROLYPOLY_SOURCE_DIR) + "/profiles", "-q"});
  ASSERT_EQ(d.exit_code, 0) << d.err;
  test::CommandResult s =
      test::run_command({kCli, "slice", folder, "--slicer", "cura-engine", "-q"});
  if (s.exit_code != 0 || !fs::exists(folder + "/toy.cura.gcode"))
    GTEST_SKIP() << "rolypoly slice --slicer cura-engine did not produce G-code: " << s.err;
  Result<Design> design = load_design(folder + "/design.json");
  ASSERT_TRUE(design);
  gcode::ReadOptions options;
  options.bead_below_nozzle = true;
  options.filament_diameter_mm = 1.75;  // rolypoly slice's default for CuraEngine
  Result<VerifyReport> r = verify_print(folder + "/toy.cura.gcode", *design, options);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(r->check.rights_itself());
  const double designed =
      design->record.result.check.upper.mass_g + design->record.result.check.base.mass_g;
  EXPECT_NEAR(r->check.whole.mass_g, designed, 0.15 * designed);
  EXPECT_LT(r->check.off_axis_mm, 0.5);
  EXPECT_NEAR(r->check.whole.center_of_mass_mm.z(),
              design->record.result.check.whole.center_of_mass_mm.z(), 1.0);
}

TEST(VerifyErrors, UnreadableInputExitsThree) {
  test::TempDir dir;
  test::CommandResult missing = test::run_command(
      {kCli, "verify", dir.file("none.gcode"), "--design", dir.file("none.json")});
  EXPECT_EQ(missing.exit_code, 3);
  EXPECT_NE(missing.err.find("error:"), std::string::npos);
  std::ofstream(dir.file("design.json")) << "{ not json";
  std::ofstream(dir.file("toy.gcode")) << "G1 X1 E1\n";
  test::CommandResult bad = test::run_command({kCli, "verify", dir.file("toy.gcode")});
  EXPECT_EQ(bad.exit_code, 3) << bad.err;
}

TEST(VerifyErrors, DesignRecordMissingFieldsIsAParseError) {
  Result<record::DesignRecord> r = parse_design_record(R"({"settings": {}})", "d.json");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kParse);
  EXPECT_EQ(r.error().where, "d.json");
  EXPECT_FALSE(parse_design_record("", "e.json"));
}

}  // namespace
}  // namespace rolypoly::verify
