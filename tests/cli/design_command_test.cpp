// Integration tests: the real `rolypoly design` binary on real files.
#include <fmt/format.h>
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
const fs::path kMeshes = fs::path(ROLYPOLY_TEST_DATA_DIR) / "mesh";

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(DesignCommand, BundledExampleDesignsIntoAToyThatRightsItself) {
  test::TempDir dir;
  const std::string out = dir.file("spot_toy");
  const test::CommandResult r = test::run_command(
      {kCli, "design", kExample.string(), "--up", "+y", "--height", "80", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("rights itself"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" g"), std::string::npos);
  EXPECT_NE(r.out.find("°"), std::string::npos);
  for (const char* f : {"upper.stl", "base.stl", "toy.3mf", "design.json"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  const nlohmann::json d = read_json(out + "/design.json");
  EXPECT_EQ(d["result"]["rights_itself"], true);
  EXPECT_LE(d["result"]["margin_ratio"].get<double>(), 0.9 + 1e-6);
  EXPECT_LT(d["result"]["off_axis_mm"].get<double>(), 0.01);
  // The default maps nominal infill through the profile measured with PrusaSlicer for the
  // print profile's pattern (gyroid).
  EXPECT_EQ(d["settings"]["density_profile"]["measured"], true);
  EXPECT_EQ(d["settings"]["density_profile"]["id"], "prusaslicer_gyroid_0.4n_0.2l");
  EXPECT_FALSE(d["regions"].empty());
  for (const auto& region : d["regions"])
    EXPECT_TRUE(fs::exists(fs::path(out) / region["file"].get<std::string>()));
  EXPECT_EQ(r.err.find("unmeasured"), std::string::npos);
}

TEST(DesignCommand, NominalDensityProfileIsLabelledUnmeasured) {
  test::TempDir dir;
  const test::CommandResult r =
      test::run_command({kCli, "design", kExample.string(), "--up", "+y", "--height", "60",
                         "--density-profile", "nominal", "-o", dir.file("t")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("unmeasured"), std::string::npos);
  EXPECT_NE(r.out.find("UNMEASURED"), std::string::npos);
  EXPECT_EQ(read_json(dir.file("t") + "/design.json")["settings"]["density_profile"]["measured"],
            false);
}

TEST(DesignCommand, JsonGoesToStdoutAndParses) {
  test::TempDir dir;
  const test::CommandResult r =
      test::run_command({kCli, "design", kExample.string(), "--up", "+y", "--height", "60", "-o",
                         dir.file("t"), "--json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json d = nlohmann::json::parse(r.out);
  EXPECT_GT(d["base"]["radius_mm"].get<double>(), 0.0);
  EXPECT_GT(d["result"]["swing_amplitude_deg"].get<double>(), 0.0);
}

TEST(DesignCommand, EverySubcommandHasHelp) {
  const test::CommandResult r = test::run_command({kCli, "design", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--height"), std::string::npos);
}

TEST(DesignCommand, MissingFileIsAClearErrorWithExitCode3) {
  test::TempDir dir;
  const test::CommandResult r =
      test::run_command({kCli, "design", dir.file("nope.stl"), "-o", dir.file("o")});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("nope.stl"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("error:"), std::string::npos);
}

// Spot with three small holes cut (54 boundary edges): filled, said so on stderr, designed.
TEST(DesignCommand, MeshWithSmallHolesIsRepairedAndDesigned) {
  test::TempDir dir;
  const test::CommandResult r =
      test::run_command({kCli, "design", (kMeshes / "spot_holes.stl").string(), "--up", "+y",
                         "--height", "80", "-o", dir.file("o")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::size_t filled = 0;
  for (std::size_t at = r.err.find("repaired: filled a hole of "); at != std::string::npos;
       at = r.err.find("repaired: filled a hole of ", at + 1))
    ++filled;
  EXPECT_EQ(filled, 3u) << r.err;
  EXPECT_NE(r.out.find("rights itself"), std::string::npos) << r.out;
  const nlohmann::json d = read_json(dir.file("o") + "/design.json");
  std::size_t recorded = 0;
  for (const auto& repair : d["input"]["validation"]["repairs"])
    recorded += repair.get<std::string>().rfind("filled a hole of ", 0) == 0;
  EXPECT_EQ(recorded, 3u) << d["input"]["validation"]["repairs"];
}

// The Stanford bunny's scan holes at its bottom are larger than the bound: refused, exit 4,
// with the holes' edges and the bound.
TEST(DesignCommand, OpenMeshWithLargeHolesIsRefusedWithExitCode4AndItsDefects) {
  test::TempDir dir;
  const test::CommandResult r =
      test::run_command({kCli, "design", (kMeshes / "bunny_zipper.stl").string(), "--up", "+y",
                         "--height", "80", "-o", dir.file("o")});
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("  defect: open boundary × "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("holes larger than the "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(10.0 % of the model's diagonal) up to which holes are filled here"),
            std::string::npos)
      << r.err;
}

TEST(DesignCommand, BadOptionIsAUsageError) {
  const test::CommandResult r =
      test::run_command({kCli, "design", kExample.string(), "--up", "sideways"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--up"), std::string::npos);
}

struct SharedMesh {
  const char* file;
  const char* up;
};

// Every clean mesh of tests/data/mesh designs into a toy that rights itself at 60, 90 and
// 120 mm, or, when the toy would not fit the printer's bed at that size, is refused with the
// largest height that fits, and designs at that height; the large bunny is left to the
// benchmark.
TEST(DesignCommand, EveryCleanSharedMeshRightsItselfAtThreeSizes) {
  const SharedMesh clean[] = {{"spot.stl", "+y"},        {"homer.stl", "+y"},
                              {"cactus.stl", "+z"},      {"screwdriver.stl", "+z"},
                              {"lion_vase.stl", "+y"},   {"teapot_closed.stl", "+y"},
                              {"spot_flipped.stl", "+y"}};
  for (const SharedMesh& m : clean)
    for (const char* height : {"60", "90", "120"}) {
      test::TempDir dir;
      const test::CommandResult r =
          test::run_command({kCli, "design", (kMeshes / m.file).string(), "--up", m.up, "--height",
                             height, "-o", dir.file("o"), "-q"});
      if (r.exit_code == 5 && r.err.find("does not fit the printer") != std::string::npos) {
        const std::string marker = "the largest --height that fits is about ";
        const std::size_t at = r.err.find(marker);
        ASSERT_NE(at, std::string::npos) << r.err;
        const double fits = std::stod(r.err.substr(at + marker.size()));
        EXPECT_LT(fits, std::stod(height)) << r.err;
        const test::CommandResult again =
            test::run_command({kCli, "design", (kMeshes / m.file).string(), "--up", m.up,
                               "--height", fmt::format("{:.0f}", fits), "-o", dir.file("o"), "-q"});
        EXPECT_EQ(again.exit_code, 0) << m.file << " at the " << fits << " mm that fit:\n"
                                      << again.err << again.out;
        continue;
      }
      EXPECT_EQ(r.exit_code, 0) << m.file << " at " << height << " mm:\n" << r.err << r.out;
    }
}

// Every broken mesh gets a clear error naming the file, or a reported repair; no crash.
TEST(DesignCommand, EveryBrokenSharedMeshGetsAClearErrorOrARepair) {
  for (const char* f :
       {"bunny_zipper.stl", "utah_teapot_newell.stl", "owl_bottom_t10k_49884.stl", "spot_holes.stl",
        "spot_defects.stl", "spot_overlap.stl", "spot_flipped.stl"}) {
    test::TempDir dir;
    const test::CommandResult r = test::run_command(
        {kCli, "design", (kMeshes / f).string(), "--height", "80", "-o", dir.file("o")});
    EXPECT_LT(r.exit_code, 128) << f << " crashed:\n" << r.err;
    if (r.exit_code == 0) {
      EXPECT_NE(r.err.find("repaired"), std::string::npos) << f;
    } else {
      EXPECT_EQ(r.exit_code, 4) << f << ":\n" << r.err;
      EXPECT_NE(r.err.find(f), std::string::npos) << f << ":\n" << r.err;
    }
  }
}

}  // namespace
}  // namespace rolypoly::cli
