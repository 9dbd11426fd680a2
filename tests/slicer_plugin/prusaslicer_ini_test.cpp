// slicer_plugin/prusaslicer/rolypoly.ini loaded by the real prusa-slicer CLI: it is
// accepted, labels the objects, and its post_process line calls the program as
// `<program> postprocess <G-code path>`; then the same line with the built rolypoly on a
// real design and on a print with no design. Skipped when prusa-slicer is absent.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "mesh/write_stl.h"
#include "slicer/slicer_test_support.h"
#include "support/run_command.h"
#include "support/solids.h"

namespace rolypoly::slicer_plugin {
namespace {

namespace fs = std::filesystem;
using slicer::test_support::have_program;
using slicer::test_support::read_text;
using slicer::test_support::write_text;

const std::string kCli = ROLYPOLY_CLI_PATH;
const std::string kSource = ROLYPOLY_SOURCE_DIR;
const std::string kIni = kSource + "/slicer_plugin/prusaslicer/rolypoly.ini";
const std::string kInstalledProgram = "/usr/local/bin/rolypoly";

// The ini as shipped, with its program path replaced (the test cannot install rolypoly).
std::string ini_with_program(const std::string& program) {
  std::string text = read_text(kIni);
  const std::string line = "post_process = " + kInstalledProgram + " postprocess\n";
  const std::size_t at = text.find(line);
  if (at == std::string::npos) return "";
  return text.replace(at, line.size(), "post_process = " + program + " postprocess\n");
}

std::string write_cube(const test::TempDir& dir) {
  const std::string stl = dir.file("cube.stl");
  EXPECT_TRUE(mesh::write_stl(test::box_mesh(Vec3(0, 0, 0), Vec3(10, 10, 10)), stl).ok());
  return stl;
}

class PrusaSlicerIni : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_program("prusa-slicer")) GTEST_SKIP() << "prusa-slicer is not installed";
  }
};

TEST_F(PrusaSlicerIni, ShipsTheDocumentedPostProcessingLine) {
  const std::string ini = read_text(kIni);
  EXPECT_NE(ini.find("\npost_process = /usr/local/bin/rolypoly postprocess\n"), std::string::npos);
  EXPECT_NE(ini.find("\ngcode_label_objects = 1\n"), std::string::npos);
  EXPECT_NE(read_text(kSource + "/slicer_plugin/prusaslicer/README.md")
                .find("\n/usr/local/bin/rolypoly postprocess\n"),
            std::string::npos);
}

// The post-processing program is a recorder here: the ini's line must hand it
// "postprocess" and the G-code path, nothing else, and the export must label objects.
TEST_F(PrusaSlicerIni, LoadsAndLabelsObjectsAndPassesTheGCodePathLast) {
  test::TempDir dir;
  const std::string recorder = dir.file("record.sh");
  write_text(recorder, "#!/bin/sh\nprintf '%s\\n' \"$@\" > '" + dir.file("argv.txt") + "'\n");
  ::chmod(recorder.c_str(), 0755);
  const std::string ini_text = ini_with_program(recorder);
  ASSERT_FALSE(ini_text.empty()) << kIni << " lacks the post_process line";
  write_text(dir.file("rolypoly.ini"), ini_text);
  const std::string gcode = dir.file("cube.gcode");
  const test::CommandResult r =
      test::run_command({"prusa-slicer", "--export-gcode", "--load", dir.file("rolypoly.ini"), "-o",
                         gcode, write_cube(dir)});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string text = read_text(gcode);
  EXPECT_NE(text.find("; printing object cube.stl"), std::string::npos);
  EXPECT_NE(text.find("; stop printing object cube.stl"), std::string::npos);
  EXPECT_NE(text.find("; gcode_label_objects = 1"), std::string::npos);
  EXPECT_NE(text.find("; filament_diameter = "), std::string::npos);  // rolypoly reads it
  EXPECT_EQ(read_text(dir.file("argv.txt")), "postprocess\n" + gcode + "\n");
}

bool have_postprocess() {
  return test::run_command({kCli, "postprocess", "--help"}).exit_code == 0;
}

// The ini's line with the built rolypoly, exporting a design into its own folder: the
// design.json beside the G-code is found and the report is written. A cylinder's toy sits on
// its axis as sliced (Spot at 40 mm would lean 6°, which fails the export: see
// tests/verify/verify_slicers_test.cpp).
TEST_F(PrusaSlicerIni, ItsLineChecksATrueDesignOnExport) {
  if (!have_postprocess()) GTEST_SKIP() << "this rolypoly has no postprocess command yet";
  test::TempDir dir;
  const std::string folder = dir.file("cylinder_toy");
  const std::string stl = dir.file("cylinder.stl");
  ASSERT_TRUE(mesh::write_stl(test::cylinder_mesh(12.0, 0.0, 28.0, 96), stl).ok());
  const test::CommandResult d =
      test::run_command({kCli, "design", stl, "--height", "30", "-o", folder, "--profiles",
                         kSource + "/profiles", "-q"});
  ASSERT_EQ(d.exit_code, 0) << d.err;
  write_text(dir.file("rolypoly.ini"), ini_with_program(kCli));
  const test::CommandResult r = test::run_command(
      {"prusa-slicer", "--export-gcode", "--dont-arrange", "--load", dir.file("rolypoly.ini"), "-o",
       folder + "/toy.gcode", folder + "/toy.3mf"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string text = read_text(folder + "/toy.gcode");
  EXPECT_NE(text.find("; rolypoly postprocess begin"), std::string::npos);
  EXPECT_NE(text.find("; rolypoly: verdict = rights itself: lean "), std::string::npos)
      << text.substr(0, 3000);
}

// No design anywhere: the export fails with rolypoly's message; from the command line the
// unprocessed G-code stays on disk, without a report.
TEST_F(PrusaSlicerIni, ItsLineFailsTheExportWhenNoDesignIsFound) {
  if (!have_postprocess()) GTEST_SKIP() << "this rolypoly has no postprocess command yet";
  test::TempDir dir;
  write_text(dir.file("rolypoly.ini"), ini_with_program(kCli));
  const std::string gcode = dir.file("cube.gcode");
  const test::CommandResult r =
      test::run_command({"prusa-slicer", "--export-gcode", "--load", dir.file("rolypoly.ini"), "-o",
                         gcode, write_cube(dir)},
                        {"ROLYPOLY_DESIGN="});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE((r.out + r.err).find("Error code: 3"), std::string::npos) << r.out << r.err;
  EXPECT_NE((r.out + r.err).find("design.json"), std::string::npos) << r.out << r.err;
  EXPECT_EQ(read_text(gcode).find("; rolypoly"), std::string::npos);
}

}  // namespace
}  // namespace rolypoly::slicer_plugin
