// `rolypoly gcode-stats` end to end: exit codes, the JSON report, errors on stderr.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class GcodeStatsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rolypoly_gcode_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

  CliRun run(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = std::string("NO_COLOR=1 '") + ROLYPOLY_CLI_PATH + "' gcode-stats " +
                            args + " > '" + out.string() + "' 2> '" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }

  fs::path dir_;
};

const std::string kFixture =
    std::string(ROLYPOLY_TEST_DATA_DIR) + "/gcode/square_two_features.gcode";

TEST_F(GcodeStatsCli, PrintsAHumanSummaryWithUnits) {
  const CliRun r = run("'" + kFixture + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("PrusaSlicer 2.5.0"), std::string::npos);
  EXPECT_NE(r.out.find("5.0 mm³"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("centre (5.00, 5.00, 0.20) mm"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Skirt/Brim (excluded)"), std::string::npos);
  EXPECT_NE(r.out.find("1m 30s"), std::string::npos);
}

TEST_F(GcodeStatsCli, JsonReportsModelExcludedAndEveryFeature) {
  const CliRun r = run("--json --density 2 '" + kFixture + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["model"]["volume_mm3"].get<double>(), 5.0, 1e-9);
  EXPECT_NEAR(j["model"]["mass_g"].get<double>(), 5.0 * 2 / 1000, 1e-12);
  EXPECT_NEAR(j["model"]["center_of_mass_mm"][0].get<double>(), 5.0, 1e-9);
  EXPECT_NEAR(j["excluded"]["volume_mm3"].get<double>(), 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(j["estimated_time_s"].get<double>(), 90.0);
  EXPECT_EQ(j["filament_diameter_source"], "file");
  ASSERT_EQ(j["objects"].size(), 2u);
  const auto& square = j["objects"][1];
  EXPECT_EQ(square["name"], "square id:0 copy 0");
  EXPECT_NEAR(square["model"]["volume_mm3"].get<double>(), 5.0, 1e-9);
  EXPECT_EQ(square["features"][0]["class"], "wall");
  EXPECT_NEAR(j["non_depositing"]["retracted_mm"].get<double>(), 0.8, 1e-9);
  // The rod along x of 20 mm, 1 mm³ at 2 g/cm³: I = m L²/12 across it.
  const auto& skirt = j["classes"]["skirt/brim"]["inertia_g_mm2"];
  EXPECT_NEAR(skirt[1][1].get<double>(), 0.002 * 400 / 12, 1e-12);
}

TEST_F(GcodeStatsCli, FilamentDiameterFlagOverridesTheFile) {
  const CliRun r = run("--json --filament-diameter 1.75 '" + kFixture + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["model"]["volume_mm3"].get<double>(), 5.0 * 3.14159265358979 * 1.75 * 1.75 / 4,
              1e-6);
  EXPECT_EQ(j["filament_diameter_source"], "caller");
}

TEST_F(GcodeStatsCli, GarbageExitsThreeWithFileAndLine) {
  const fs::path stl = write("cube.stl", "solid cube\n facet normal 0 0 1\n");
  CliRun r = run("'" + stl.string() + "'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err.rfind("error: " + stl.string() + ":1: ", 0), 0u) << r.err;
  EXPECT_TRUE(r.out.empty());

  const fs::path bad = write("bad.gcode", "G1 X0\nG1 X1 E1\nG1 X1.2.3 E2\n");
  r = run("'" + bad.string() + "'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err.rfind("error: " + bad.string() + ":3: ", 0), 0u) << r.err;

  const fs::path binary = write("blob.gcode", std::string("\x89PNG\r\n\x1a\n\0\0", 10));
  EXPECT_EQ(run("'" + binary.string() + "'").exit_code, 3);
  EXPECT_EQ(run("'" + (dir_ / "missing.gcode").string() + "'").exit_code, 3);
  EXPECT_EQ(run("'" + write("empty.gcode", "").string() + "'").exit_code, 3);
}

TEST_F(GcodeStatsCli, MissingDiameterSaysWhichFlagToGive) {
  const fs::path cura = write("cura.gcode", ";FLAVOR:Marlin\n;TYPE:WALL-OUTER\nG1 X10 E2\n");
  const CliRun r = run("'" + cura.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--filament-diameter"), std::string::npos) << r.err;
  EXPECT_EQ(run("--filament-diameter 2.85 '" + cura.string() + "'").exit_code, 0);
  EXPECT_EQ(run("--density -1 '" + cura.string() + "'").exit_code, 2);
}

}  // namespace
