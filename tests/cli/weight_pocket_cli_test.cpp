// `rolypoly design --weight-pocket`: the real binary on the bundled example (spot, 80 mm),
// with and without a 12.7 mm steel ball.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/run_command.h"

namespace rolypoly::cli {
namespace {

namespace fs = std::filesystem;
const std::string kCli = ROLYPOLY_CLI_PATH;
const fs::path kExample = fs::path(ROLYPOLY_SOURCE_DIR) / "examples" / "spot.stl";
const std::string kProfiles = std::string(ROLYPOLY_SOURCE_DIR) + "/profiles";

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

test::CommandResult design(const std::string& out, const std::vector<std::string>& extra) {
  std::vector<std::string> argv{kCli, "design", kExample.string(), "--up",   "+y", "--height", "80",
                                "-o", out,      "--profiles",      kProfiles};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return test::run_command(argv);
}

TEST(WeightPocketCommand, ASteelBallLowersTheCentreOfMassAndTheToyStillRightsItself) {
  test::TempDir dir;
  const test::CommandResult plain = design(dir.file("plain"), {"-q"});
  const test::CommandResult ball = design(dir.file("ball"), {"--weight-pocket", "steel-ball:12.7"});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  ASSERT_EQ(ball.exit_code, 0) << ball.err;
  EXPECT_NE(ball.out.find("weight        steel-ball:12.7: 8.42 g"), std::string::npos) << ball.out;
  EXPECT_NE(ball.out.find("M601 at plate z"), std::string::npos);
  const nlohmann::json p = read_json(dir.file("plain") + "/design.json");
  const nlohmann::json b = read_json(dir.file("ball") + "/design.json");
  EXPECT_TRUE(p.at("weight_pocket").is_null());
  ASSERT_FALSE(b.at("weight_pocket").is_null());
  EXPECT_EQ(b["result"]["rights_itself"], true);
  const double cm_plain = p["result"]["mass"]["center_of_mass_mm"][2].get<double>();
  const double cm_ball = b["result"]["mass"]["center_of_mass_mm"][2].get<double>();
  EXPECT_LT(cm_ball, cm_plain - 0.5);
  // The base's mass includes the ball, less the plastic of its cavity.
  const double rho = 1.24e-3;
  const double base_plastic = rho * b["base"]["volume_mm3"].get<double>();
  EXPECT_NEAR(b["base"]["mass"]["mass_g"].get<double>(), base_plastic + 8.4194, 1e-3);
  // The whole toy's mass is U's plus the base's.
  EXPECT_NEAR(
      b["result"]["mass"]["mass_g"].get<double>(),
      b["upper"]["mass"]["mass_g"].get<double>() + b["base"]["mass"]["mass_g"].get<double>(), 1e-9);
  // The ball lets the base swing further at the same margin: 2ar grows.
  const double t_plain =
      2 * p["base"]["a_per_mm"].get<double>() * p["base"]["radius_mm"].get<double>();
  const double t_ball =
      2 * b["base"]["a_per_mm"].get<double>() * b["base"]["radius_mm"].get<double>();
  EXPECT_GT(t_ball, t_plain);
  EXPECT_LE(b["result"]["margin_ratio"].get<double>(),
            b["settings"]["margin_limit"].get<double>() + 1e-6);
}

TEST(WeightPocketCommand, CoinsByShortNameAndTheEnderPausesWithM0) {
  test::TempDir dir;
  const test::CommandResult r = design(
      dir.file("t"), {"--weight-pocket", "us-penny:3", "--printer", "creality_ender3", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json w = read_json(dir.file("t") + "/design.json").at("weight_pocket");
  EXPECT_EQ(w.at("kind"), "coins");
  EXPECT_EQ(w.at("count"), 3);
  EXPECT_NEAR(w.at("weight_mass_g").get<double>(), 7.5, 1e-12);
  EXPECT_NEAR(w.at("cavity").at("height_mm").get<double>(), 3 * 1.52 + 0.3, 1e-12);
  EXPECT_EQ(w.at("pause_gcode"), "M0");
}

TEST(WeightPocketCommand, ABadSpecIsAUsageErrorThatListsTheChoices) {
  test::TempDir dir;
  const test::CommandResult r = design(dir.file("t"), {"--weight-pocket", "lead-ball:10"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("steel-ball:DIAMETER_MM"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("ball-1/2in"), std::string::npos);
}

TEST(WeightPocketCommand, AWeightTooBigForTheBaseIsInfeasibleAndSaysWhatToChange) {
  test::TempDir dir;
  // A stack of 100 two-euro coins needs a base 222 mm high: the MK3S prints 210 mm.
  const test::CommandResult r = design(dir.file("t"), {"--weight-pocket", "euro-2:100"});
  EXPECT_EQ(r.exit_code, 5) << r.err << r.out;
  EXPECT_NE(r.err.find("smaller"), std::string::npos) << r.err;
}

TEST(WeightPocketCommand, HelpListsTheStandardWeights) {
  const test::CommandResult r = test::run_command({kCli, "design", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* name : {"--weight-pocket", "ball-1/2in", "euro-1", "coins:DIAMETER_MM"})
    EXPECT_NE(r.out.find(name), std::string::npos) << name;
}

}  // namespace
}  // namespace rolypoly::cli
