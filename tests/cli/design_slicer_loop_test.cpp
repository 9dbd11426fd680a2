// rolypoly design --slicer: the loop with the real slicers on Spot (lopsided: its head
// pulls forward), 40 mm tall, where the design's shell model misses what the slicers lay
// by up to 0.3 mm sideways. Skipped when a slicer is absent.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>

#include "support/run_command.h"

namespace rolypoly::cli {
namespace {

const std::string kCli = ROLYPOLY_CLI_PATH;

using test::have_program;

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

struct LoopCase {
  const char* slicer;
  const char* program;
  const char* gcode;
  const char* verify_extra;  // CuraEngine's G-code does not name its filament
};

class DesignSlicerLoop : public ::testing::TestWithParam<LoopCase> {};

TEST_P(DesignSlicerLoop, BringsTheAsSlicedCentreOfMassOntoTheAxisInAtMostThreeRounds) {
  const LoopCase& c = GetParam();
  if (!have_program(c.program)) GTEST_SKIP() << c.program << " is not installed";
  test::TempDir dir;
  const std::string folder = dir.file("spot_toy");
  test::CommandResult d = test::run_command(
      {kCli, "design", std::string(ROLYPOLY_SOURCE_DIR) + "/examples/spot.stl", "--up", "+y",
       "--height", "40", "-o", folder, "--profiles", std::string(ROLYPOLY_SOURCE_DIR) + "/profiles",
       "--slicer", c.slicer, "--slicer-rounds", "3"});
  ASSERT_EQ(d.exit_code, 0) << d.err;
  // Each round is reported, and the design record says how many it took.
  EXPECT_NE(d.err.find("slicer round 1: as sliced"), std::string::npos) << d.err;
  const nlohmann::json design = read_json(folder + "/design.json");
  std::string note;
  for (const auto& n : design["notes"])
    if (n.get<std::string>().find("fitted to") == 0) note = n.get<std::string>();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(note, m, std::regex("in ([0-9]+) slicing round")) && !note.empty())
      << note;
  EXPECT_LE(std::stoi(m[1]), 3);
  EXPECT_EQ(note.find("not within"), std::string::npos) << note;
  // The summary gives the slicer's print time, and every shift it or design.json's notes
  // name is the one design.json records (the refit may have moved U since the design).
  EXPECT_NE(d.out.find("print time    "), std::string::npos) << d.out;
  const auto& shift = design["upper"]["shift_on_base_mm"];
  const double moved = std::hypot(shift[0].get<double>(), shift[1].get<double>());
  std::string texts = d.out;
  for (const auto& n : design["notes"]) texts += "\n" + n.get<std::string>();
  const std::regex shifted("(?:shifted|puts U) ([0-9.]+) mm");
  for (auto it = std::sregex_iterator(texts.begin(), texts.end(), shifted);
       it != std::sregex_iterator(); ++it)
    EXPECT_NEAR(std::stod((*it)[1]), moved, 0.006) << (*it)[0];

  // The G-code of the last round, measured on its own.
  std::vector<std::string> verify = {kCli, "verify", folder + "/" + c.gcode, "--json", "-q"};
  if (*c.verify_extra) {
    verify.push_back("--filament-diameter");
    verify.push_back(c.verify_extra);
  }
  test::CommandResult v = test::run_command(verify);
  ASSERT_EQ(v.exit_code, 0) << v.err;
  const nlohmann::json j = nlohmann::json::parse(v.out);
  EXPECT_LT(j["verdict"]["off_axis_mm"].get<double>(), 0.05);
  // And it is the toy the design record describes.
  const double mass = j["toy"]["mass_g"].get<double>();
  const double designed = design["result"]["mass"]["mass_g"].get<double>();
  EXPECT_NEAR(mass, designed, 0.03 * designed);
  EXPECT_NEAR(j["toy"]["center_of_mass_mm"][2].get<double>(),
              design["result"]["mass"]["center_of_mass_mm"][2].get<double>(), 0.5);
  // The modifiers land where designed: each region holding a real share of the infill gets
  // its predicted sparse deposit within 10 % (one-cell regions of a few mm³ are noise); a
  // solid one within 15 %, as slice_command_test's regions (its solid infill meets the skins
  // and vertical shells in its cells, which the layer model counts with the shell).
  double total = 0.0;
  for (const auto& r : j["regions"]) total += r["predicted_sparse_mm3"].get<double>();
  for (const auto& r : j["regions"]) {
    if (r["predicted_sparse_mm3"].get<double>() > 0.05 * total) {
      const bool solid = r["nominal_infill_percent"].get<double>() >= 100.0 - 1e-9;
      EXPECT_NEAR(r["ratio"].get<double>(), 1.0, solid ? 0.15 : 0.10) << r.dump();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    RealSlicers, DesignSlicerLoop,
    ::testing::Values(LoopCase{"prusa-slicer", "prusa-slicer", "toy.gcode", ""},
                      LoopCase{"cura-engine", "CuraEngine", "toy.cura.gcode", "1.75"}),
    [](const auto& info) {
      return std::string(info.param.program) == "CuraEngine" ? "CuraEngine" : "PrusaSlicer";
    });

TEST(DesignSlicerLoopErrors, AnUnknownSlicerIsAUsageError) {
  test::TempDir dir;
  test::CommandResult d = test::run_command(
      {kCli, "design", std::string(ROLYPOLY_SOURCE_DIR) + "/examples/spot.stl", "--up", "+y",
       "--height", "40", "-o", dir.file("t"), "--profiles",
       std::string(ROLYPOLY_SOURCE_DIR) + "/profiles", "--slicer", "simplify3d", "-q"});
  EXPECT_EQ(d.exit_code, 2) << d.err;
  EXPECT_NE(d.err.find("simplify3d"), std::string::npos) << d.err;
}

}  // namespace
}  // namespace rolypoly::cli
