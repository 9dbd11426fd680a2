// `rolypoly design` runs the analysis, writes report.html and prints its figures.
#include <gtest/gtest.h>

#include <filesystem>

#include "support/run_command.h"

namespace rolypoly::cli {
namespace {

namespace fs = std::filesystem;

TEST(AnalysisCli, DesignWritesTheReportAndPrintsItsFiguresWithUnits) {
  test::TempDir dir;
  const std::string out = dir.file("spot_toy");
  const fs::path example = fs::path(ROLYPOLY_SOURCE_DIR) / "examples" / "spot.stl";
  const test::CommandResult r =
      test::run_command({ROLYPOLY_CLI_PATH, "design", example.string(), "--up", "+y", "--height",
                         "80", "-o", out, "--verbose"});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  for (const char* f : {"report.html", "tilt.svg", "tilt_polar.svg", "rocking.svg", "section.svg",
                        "tolerance.svg", "assembly.svg"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  for (const char* s : {"rights itself from up to", "° (worst azimuth", " mJ", "period",
                        " s (formula", "% of 1000", "expected lean", "report.html"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  // By default the margin is lowered until the printed layer steps stall it under 1°.
  EXPECT_NE(r.out.find("layer steps of the printed dome stall the toy less than 1°"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("stall 0.0°"), std::string::npos) << r.out;

  // With the margin the user chose, the base is meshed finely enough that its facets
  // stall the toy under 1°.
  const test::CommandResult chosen =
      test::run_command({ROLYPOLY_CLI_PATH, "design", example.string(), "--up", "+y", "--height",
                         "80", "--margin", "0.9", "-o", dir.file("m")});
  ASSERT_EQ(chosen.exit_code, 0) << chosen.err;
  EXPECT_NE(chosen.out.find("so that its facets stall the toy at most"), std::string::npos)
      << chosen.out;
  EXPECT_EQ(chosen.out.find("margin limit lowered"), std::string::npos) << chosen.out;
}

}  // namespace
}  // namespace rolypoly::cli
