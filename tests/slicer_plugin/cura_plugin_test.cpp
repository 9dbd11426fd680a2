// The Cura plugin (slicer_plugin/cura/RolyPoly.py) run by Cura 4.13's own post-processing
// code from the Debian `cura` package, on CuraEngine G-code of a real design, through the
// harness cura_script_harness.py (which says what it stubs). Each test is one harness case;
// the harness makes the assertions on the G-code list and prints what failed.
// Skipped when CuraEngine, Cura's PostProcessingPlugin or `rolypoly postprocess` is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "slicer/slicer_test_support.h"
#include "support/run_command.h"

namespace rolypoly::slicer_plugin {
namespace {

namespace fs = std::filesystem;
using slicer::test_support::have_program;
using slicer::test_support::read_text;

const std::string kCli = ROLYPOLY_CLI_PATH;
const std::string kSource = ROLYPOLY_SOURCE_DIR;
const std::string kCuraScriptBase = "/usr/lib/cura/plugins/PostProcessingPlugin/Script.py";
constexpr int kHarnessSkip = 77;

// Debian's interpreter sees Cura's and Uranium's modules in /usr/lib/python3/dist-packages;
// another python3 first on PATH (pyenv) may not.
std::string python() { return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3"; }

std::string missing_prerequisite() {
  if (!fs::exists(kCuraScriptBase)) return "Cura 4.13 (Debian package cura) is not installed";
  if (!have_program(python())) return "python3 is not installed";
  if (!have_program("CuraEngine")) return "CuraEngine is not installed";
  if (test::run_command({kCli, "postprocess", "--help"}).exit_code != 0)
    return "this rolypoly has no postprocess command yet";
  return "";
}

// One design of spot, its CuraEngine G-code, and a design whose base is twice as curved
// (R = 1/(2a) halves and falls below the printed centre of mass: it cannot right itself).
class CuraPlugin : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    skip_ = missing_prerequisite();
    if (!skip_.empty()) return;
    dir_ = std::make_unique<test::TempDir>();
    const std::string folder = dir_->file("spot_toy");
    test::CommandResult d =
        test::run_command({kCli, "design", kSource + "/examples/spot.stl", "--up", "+y", "--height",
                           "40", "-o", folder, "--profiles", kSource + "/profiles", "-q"});
    setup_log_ = d.err;
    if (d.exit_code != 0) return;
    test::CommandResult s =
        test::run_command({kCli, "slice", folder, "--slicer", "cura-engine", "-q"});
    setup_log_ += s.err;
    if (s.exit_code != 0 || !fs::exists(folder + "/toy.cura.gcode")) return;
    gcode_ = folder + "/toy.cura.gcode";
    design_ = folder + "/design.json";
    nlohmann::json doc = nlohmann::json::parse(read_text(design_));
    doc["base"]["a_per_mm"] = 2.0 * doc["base"]["a_per_mm"].get<double>();
    flipped_ = folder + "/flipped_design.json";  // beside the part meshes
    std::ofstream(flipped_) << doc.dump();
  }
  static void TearDownTestSuite() { dir_.reset(); }

  void SetUp() override {
    if (!skip_.empty()) GTEST_SKIP() << skip_;
    ASSERT_FALSE(gcode_.empty()) << "rolypoly design/slice failed: " << setup_log_;
  }

  // Runs one harness case on a copy of the G-code; returns its exit code and output.
  static test::CommandResult run_case(const std::string& name, const std::string& design) {
    const std::string work = dir_->file("work_" + name);
    fs::create_directories(work);
    return test::run_command({python(), kSource + "/tests/slicer_plugin/cura_script_harness.py",
                              name, "--script", kSource + "/slicer_plugin/cura/RolyPoly.py",
                              "--rolypoly", kCli, "--gcode", gcode_, "--work", work, "--design",
                              design});
  }

  static void expect_case(const std::string& name, const std::string& design) {
    const test::CommandResult r = run_case(name, design);
    if (r.exit_code == kHarnessSkip) GTEST_SKIP() << r.out;
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  }

  static std::unique_ptr<test::TempDir> dir_;
  static std::string skip_, setup_log_, gcode_, design_, flipped_;
};
std::unique_ptr<test::TempDir> CuraPlugin::dir_;
std::string CuraPlugin::skip_, CuraPlugin::setup_log_, CuraPlugin::gcode_, CuraPlugin::design_,
    CuraPlugin::flipped_;

// Each test process designs and slices once (about 10 s), so the cases are grouped.
//  rights_itself: report block in the header element, verdict "rights itself", the same
//    elements and layer boundaries, nothing changed but the block and E numbers, Cura's
//    material_diameter and the design passed;
//  check_only: the same with no move changed;
//  design_beside_model: no design.json set, the one beside the loaded toy.cura.3mf used.
TEST_F(CuraPlugin, PutsTheReportInTheHeaderAndKeepsCurasLayerList) {
  for (const char* name : {"rights_itself", "check_only", "design_beside_model"}) {
    SCOPED_TRACE(name);
    expect_case(name, design_);
  }
}

// Cura ignores a script's exceptions: each failure must be in the file (an ERROR block,
// the G-code otherwise unchanged) and on screen (one error message).
TEST_F(CuraPlugin, FailuresLeaveTheGCodeUnchangedWithAnErrorBlockAndMessage) {
  const std::pair<const char*, std::string> cases[] = {
      {"would_not_right_itself", flipped_}, {"no_design", ""}, {"no_executable", design_}};
  for (const auto& [name, design] : cases) {
    SCOPED_TRACE(name);
    expect_case(name, design);
  }
}

// The harness must be able to fail: a script that hands Cura's list back untouched has
// no report, and one that loses the end code breaks the list's shape.
TEST_F(CuraPlugin, HarnessRejectsAScriptThatDoesNothingOrLosesAnElement) {
  const std::string real = read_text(kSource + "/slicer_plugin/cura/RolyPoly.py");
  for (const char* broken : {"RolyPoly.execute = lambda self, data: data\n",
                             "_real = RolyPoly.execute\n"
                             "RolyPoly.execute = lambda self, data: _real(self, data)[:-1]\n"}) {
    SCOPED_TRACE(broken);
    const std::string work = dir_->file("work_broken");
    fs::remove_all(work);
    fs::create_directories(work);
    std::ofstream(work + "/RolyPoly.py") << real << "\n" << broken;
    const test::CommandResult r =
        test::run_command({python(), kSource + "/tests/slicer_plugin/cura_script_harness.py",
                           "rights_itself", "--script", work + "/RolyPoly.py", "--rolypoly", kCli,
                           "--gcode", gcode_, "--work", work, "--design", design_});
    if (r.exit_code == kHarnessSkip) GTEST_SKIP() << r.out;
    EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
    EXPECT_NE(r.out.find("FAIL: "), std::string::npos) << r.out;
  }
}

}  // namespace
}  // namespace rolypoly::slicer_plugin
