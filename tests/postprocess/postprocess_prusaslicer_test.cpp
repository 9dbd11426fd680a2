// rolypoly postprocess as PrusaSlicer's post-processing script: the real prusa-slicer CLI
// runs the built rolypoly on a real design (skipped when prusa-slicer is absent), and the
// safety of the in-place edit: killed, failing, read-only, missing, run twice.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "support/moved_design.h"
#include "support/run_command.h"

namespace rolypoly::postprocess {
namespace {

namespace fs = std::filesystem;
const std::string kCli = ROLYPOLY_CLI_PATH;

using test::have_program;

std::string read_text(const fs::path& p) { return test::read_text(p.string()); }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::string block_of(const std::string& gcode) {
  const std::size_t b = gcode.find("; rolypoly postprocess begin");
  const std::size_t e = gcode.find("; rolypoly postprocess end");
  if (b == std::string::npos || e == std::string::npos) return {};
  return gcode.substr(b, e - b);
}

// A design of Spot (40 mm), sliced once by prusa-slicer with rolypoly as its post-processing
// script and once without.
class PostprocessPrusaSlicer : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!have_program("prusa-slicer")) return;
    dir_ = std::make_unique<test::TempDir>();
    const std::string spot = std::string(ROLYPOLY_SOURCE_DIR) + "/examples/spot.stl";
    folder_ = dir_->file("spot_toy");
    test::CommandResult d =
        test::run_command({kCli, "design", spot, "--up", "+y", "--height", "40", "-o", folder_,
                           "--profiles", std::string(ROLYPOLY_SOURCE_DIR) + "/profiles", "-q"});
    if (d.exit_code != 0) return;
    raw_ = folder_ + "/raw.gcode";
    processed_ = folder_ + "/toy.gcode";
    test::CommandResult raw = test::run_command(
        {"prusa-slicer", "--export-gcode", "--dont-arrange", "-o", raw_, folder_ + "/toy.3mf"});
    // Spot at 40 mm rests leaning about 4° even corrected (the loop of design --slicer is
    // what brings it onto the axis): allowed here, refused by default (see below).
    processed_run_ = test::run_command({"prusa-slicer", "--export-gcode", "--dont-arrange",
                                        "--post-process", kCli + " postprocess --max-lean 30", "-o",
                                        processed_, folder_ + "/toy.3mf"});
    if (raw.exit_code != 0) raw_.clear();
  }
  static void TearDownTestSuite() { dir_.reset(); }

  void SetUp() override {
    if (!have_program("prusa-slicer")) GTEST_SKIP() << "prusa-slicer is not installed";
    ASSERT_FALSE(raw_.empty()) << "rolypoly design or prusa-slicer failed";
  }

  // A copy of the raw G-code in the design folder, so that design.json is found beside it.
  static std::string copy_of_raw(const std::string& name) {
    const std::string p = folder_ + "/" + name;
    fs::copy_file(raw_, p, fs::copy_options::overwrite_existing);
    return p;
  }

  // The design with U's mesh moved `dx` mm along x: the printed U, found by its walls, then
  // sits dx off the axis in the toy frame, a known, exact error the correction must take back.
  static std::string shifted_design(double dx) {
    return test::design_with_upper_moved(folder_, dir_->file("shifted_" + std::to_string(dx)), dx);
  }

  static std::string flipped_design() {  // twice the curvature: it cannot right itself
    nlohmann::json doc = nlohmann::json::parse(read_text(folder_ + "/design.json"));
    doc["base"]["a_per_mm"] = 2.0 * doc["base"]["a_per_mm"].get<double>();
    const std::string p = folder_ + "/flipped.json";  // beside the meshes
    std::ofstream(p) << doc.dump();
    return p;
  }

  static std::unique_ptr<test::TempDir> dir_;
  static std::string folder_, raw_, processed_;
  static test::CommandResult processed_run_;
};
std::unique_ptr<test::TempDir> PostprocessPrusaSlicer::dir_;
std::string PostprocessPrusaSlicer::folder_, PostprocessPrusaSlicer::raw_,
    PostprocessPrusaSlicer::processed_;
test::CommandResult PostprocessPrusaSlicer::processed_run_;

TEST_F(PostprocessPrusaSlicer, TheSlicerRunsItAndTheHeaderCarriesTheReport) {
  ASSERT_EQ(processed_run_.exit_code, 0) << processed_run_.err;
  const std::string gcode = read_text(processed_);
  const std::size_t at = gcode.find("; rolypoly postprocess begin");
  ASSERT_NE(at, std::string::npos);
  EXPECT_LT(at, gcode.find("\nG1 "));  // in the header, before the first move
  const std::string block = block_of(gcode);
  EXPECT_NE(block.find("; rolypoly: verdict = rights itself"), std::string::npos) << block;
  for (const char* key :
       {"mass = ", "centre_of_mass = ", "margin = ", "lean = ", "amplitude = ", "body_hash = "})
    EXPECT_NE(block.find(key), std::string::npos) << key;
  EXPECT_NE(block.find(" g (designed"), std::string::npos);
  EXPECT_NE(block.find(" degrees"), std::string::npos);
  // What the header says is what verify measures on the file.
  test::CommandResult v = test::run_command({kCli, "verify", processed_, "--json", "-q"});
  ASSERT_EQ(v.exit_code, 0) << v.err;
  const nlohmann::json j = nlohmann::json::parse(v.out);
  char off[32];
  std::snprintf(off, sizeof off, "%.3f mm", j["verdict"]["off_axis_mm"].get<double>());
  EXPECT_NE(block.find(std::string("off_axis = ") + off), std::string::npos) << block;
  // The correction moved it towards the axis (how far ±15 % reaches depends on the toy:
  // at 40 mm, less than 0.1 mm; the loop of rolypoly design --slicer closes the rest).
  test::CommandResult raw = test::run_command({kCli, "verify", raw_, "--json", "-q"});
  const double off_raw = nlohmann::json::parse(raw.out)["verdict"]["off_axis_mm"].get<double>();
  if (off_raw > 0.05) {
    EXPECT_NE(block.find("; rolypoly: correction = sparse infill of "), std::string::npos) << block;
    EXPECT_LT(j["verdict"]["off_axis_mm"].get<double>(), off_raw - 0.02);
  }
}

TEST_F(PostprocessPrusaSlicer, ACorrectionIsAppliedToSparseInfillOnlyAndMeasuredAgain) {
  const std::string gcode = copy_of_raw("lopsided.gcode");
  const std::string design = shifted_design(0.3);
  test::CommandResult before =
      test::run_command({kCli, "verify", gcode, "--design", design, "--json", "-q"});
  const double off_before =
      nlohmann::json::parse(before.out)["verdict"]["off_axis_mm"].get<double>();
  ASSERT_GT(off_before, 0.1);
  test::CommandResult pp = test::run_command(
      {kCli, "postprocess", gcode, "--design", design, "--max-lean", "30", "--json", "-q"});
  ASSERT_EQ(pp.exit_code, 0) << pp.err;
  const nlohmann::json r = nlohmann::json::parse(pp.out);
  EXPECT_EQ(r["outcome"], "sparse infill corrected, report written");
  EXPECT_LE(r["correction"]["largest_change_percent"].get<double>(), 15.0 + 1e-9);
  test::CommandResult after =
      test::run_command({kCli, "verify", gcode, "--design", design, "--json", "-q"});
  const nlohmann::json a = nlohmann::json::parse(after.out);
  // ±15 % of the sparse infill moves Spot at 40 mm by about 0.03 mm (measured 0.175 → 0.145).
  EXPECT_LT(a["verdict"]["off_axis_mm"].get<double>(), off_before - 0.02);
  // Measured again: the report is the corrected file's measurement, which the plan predicted.
  EXPECT_NEAR(r["center_of_mass_mm"][1].get<double>(),
              r["correction"]["predicted_center_of_mass_mm"][1].get<double>(), 3e-3);
  EXPECT_NEAR(a["verdict"]["off_axis_mm"].get<double>(), r["off_axis_mm"].get<double>(), 1e-6);
  // Only E numbers of sparse infill (and, with absolute E, the E positions after them)
  // changed: same lines otherwise, walls and skins untouched.
  const std::vector<std::string> old_lines = lines_of(read_text(raw_));
  std::vector<std::string> new_lines;
  for (const std::string& l : lines_of(read_text(gcode)))
    if (l.rfind("; rolypoly", 0) != 0) new_lines.push_back(l);
  ASSERT_EQ(new_lines.size(), old_lines.size());
  std::size_t changed = 0;
  for (std::size_t i = 0; i < old_lines.size(); ++i) {
    if (old_lines[i] == new_lines[i]) continue;
    ++changed;
    const std::size_t e_old = old_lines[i].find(" E"), e_new = new_lines[i].find(" E");
    ASSERT_NE(e_old, std::string::npos) << old_lines[i];
    EXPECT_EQ(old_lines[i].substr(0, e_old), new_lines[i].substr(0, e_new));
  }
  EXPECT_GT(changed, 100u);
  const double mass_before = nlohmann::json::parse(before.out)["upper"]["mass_g"].get<double>();
  const double mass_after = a["upper"]["mass_g"].get<double>();
  // Walls and skins keep their material: the whole change is the planned sparse-infill change.
  EXPECT_NEAR(mass_after - mass_before, r["correction"]["material_change_g"].get<double>(), 0.005);
  EXPECT_NEAR(a["base"]["mass_g"].get<double>(),
              nlohmann::json::parse(before.out)["base"]["mass_g"].get<double>(), 1e-6);
}

TEST_F(PostprocessPrusaSlicer, AFailingCheckFailsTheSlicersExportWithOurMessage) {
  const std::string out = folder_ + "/fails.gcode";
  test::CommandResult s =
      test::run_command({"prusa-slicer", "--export-gcode", "--dont-arrange", "--post-process",
                         kCli + " postprocess", "-o", out, folder_ + "/toy.3mf"},
                        {"ROLYPOLY_DESIGN=" + flipped_design()});
  EXPECT_NE(s.exit_code, 0);
  EXPECT_NE((s.out + s.err).find("would not right itself"), std::string::npos) << s.out << s.err;
}

// Leaning is measured against --max-lean: a hundredth of a degree makes this toy (sliced
// without the loop, a few hundredths of a millimetre off the axis at best) one that leans.
TEST_F(PostprocessPrusaSlicer, ALeaningToyFailsTheSlicersExportNamingTheLean) {
  const std::string out = folder_ + "/leans.gcode";
  test::CommandResult s =
      test::run_command({"prusa-slicer", "--export-gcode", "--dont-arrange", "--post-process",
                         kCli + " postprocess --max-lean 0.01", "-o", out, folder_ + "/toy.3mf"});
  EXPECT_NE(s.exit_code, 0);
  const std::string said = s.out + s.err;
  EXPECT_NE(said.find("rights itself but leans"), std::string::npos) << said;
  EXPECT_NE(said.find("mm off the axis"), std::string::npos) << said;
  EXPECT_NE(said.find("--max-lean"), std::string::npos) << said;
}

TEST_F(PostprocessPrusaSlicer, ARejectedToyLeavesTheFileByteForByte) {
  const std::string gcode = copy_of_raw("rejected.gcode");
  test::CommandResult pp =
      test::run_command({kCli, "postprocess", gcode, "--design", flipped_design(), "-q"});
  EXPECT_EQ(pp.exit_code, 5) << pp.err;
  EXPECT_NE(pp.err.find(gcode), std::string::npos);
  EXPECT_NE(pp.err.find("--margin"), std::string::npos);  // says what to change
  EXPECT_EQ(read_text(gcode), read_text(raw_));
  for (const auto& e : fs::directory_iterator(folder_))  // no temporaries left
    EXPECT_EQ(e.path().filename().string().find(".rejected.gcode."), std::string::npos);
}

TEST_F(PostprocessPrusaSlicer, RunningItTwiceChangesNothingTheSecondTime) {
  const std::string gcode = copy_of_raw("twice.gcode");
  ASSERT_EQ(test::run_command({kCli, "postprocess", gcode, "--design", shifted_design(0.15),
                               "--max-lean", "30", "-q"})
                .exit_code,
            0);
  const std::string first = read_text(gcode);
  test::CommandResult again = test::run_command(
      {kCli, "postprocess", gcode, "--design", shifted_design(0.15), "--max-lean", "30"});
  EXPECT_EQ(again.exit_code, 0);
  EXPECT_NE(again.out.find("already post-processed"), std::string::npos) << again.out;
  EXPECT_EQ(read_text(gcode), first);
  // A file changed after the report gets measured again, and the old block replaced.
  { std::ofstream(gcode, std::ios::app) << "M117 edited\n"; }
  test::CommandResult edited = test::run_command(
      {kCli, "postprocess", gcode, "--design", shifted_design(0.15), "--max-lean", "30", "-q"});
  EXPECT_EQ(edited.exit_code, 0) << edited.err;
  const std::string text = read_text(gcode);
  EXPECT_EQ(text.find("; rolypoly postprocess begin"), text.rfind("; rolypoly postprocess begin"));
}

TEST_F(PostprocessPrusaSlicer, CheckOnlyReportsWithoutTouchingTheFile) {
  const std::string gcode = copy_of_raw("check.gcode");
  test::CommandResult pp =
      test::run_command({kCli, "postprocess", gcode, "--design", shifted_design(0.15),
                         "--check-only", "--max-lean", "30", "--json", "-q"});
  EXPECT_EQ(pp.exit_code, 0) << pp.err;
  EXPECT_EQ(nlohmann::json::parse(pp.out)["outcome"], "checked only: unchanged");
  EXPECT_EQ(read_text(gcode), read_text(raw_));
}

TEST_F(PostprocessPrusaSlicer, KilledMidWriteTheOriginalIsIntact) {
  const std::string gcode = copy_of_raw("killed.gcode");
  const int watch_fd = inotify_init1(IN_CLOEXEC);
  ASSERT_GE(watch_fd, 0);
  ASSERT_GE(inotify_add_watch(watch_fd, folder_.c_str(), IN_CREATE), 0);
  const std::string design = shifted_design(0.15);  // a correction: two temporaries, more time
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    execl(kCli.c_str(), kCli.c_str(), "postprocess", gcode.c_str(), "--design", design.c_str(),
          "--max-lean", "30", "-q", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it the moment it creates its first temporary beside the G-code.
  alignas(inotify_event) char buf[4096];
  bool seen = false;
  while (!seen) {
    const ssize_t n = read(watch_fd, buf, sizeof buf);
    if (n <= 0) break;
    for (char* p = buf; p < buf + n;) {
      const auto* ev = reinterpret_cast<const inotify_event*>(p);
      if (ev->len > 0 && std::string(ev->name).find(".killed.gcode.") == 0) seen = true;
      p += sizeof(inotify_event) + ev->len;
    }
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  close(watch_fd);
  ASSERT_TRUE(seen);
  EXPECT_TRUE(WIFSIGNALED(status)) << "finished before it could be killed";
  EXPECT_EQ(read_text(gcode), read_text(raw_));
}

TEST(PostprocessErrors, MissingReadOnlyAndUnknownDesignAreClearErrors) {
  test::TempDir dir;
  test::CommandResult missing = test::run_command({kCli, "postprocess", dir.file("none.gcode")});
  EXPECT_EQ(missing.exit_code, 3);
  EXPECT_NE(missing.err.find(dir.file("none.gcode")), std::string::npos) << missing.err;
  const std::string gcode = dir.file("a.gcode");
  std::ofstream(gcode) << "G1 X1 Y1 E1\n";
  test::CommandResult no_design = test::run_command({kCli, "postprocess", gcode});
  EXPECT_EQ(no_design.exit_code, 3);
  EXPECT_NE(no_design.err.find("design.json"), std::string::npos) << no_design.err;
  // A read-only G-code with a valid design: refused before anything is written.
  const std::string design =
      std::string(ROLYPOLY_SOURCE_DIR) + "/tests/data/bad/negative_density.json";
  std::ofstream(dir.file("design.json")) << read_text(design);
  test::CommandResult bad_design = test::run_command({kCli, "postprocess", gcode});
  EXPECT_EQ(bad_design.exit_code, 3);
  EXPECT_NE(bad_design.err.find("design.json"), std::string::npos) << bad_design.err;
}

TEST_F(PostprocessPrusaSlicer, AReadOnlyGcodeIsRefusedAndKept) {
  const std::string gcode = copy_of_raw("readonly.gcode");
  fs::permissions(gcode, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  test::CommandResult pp = test::run_command({kCli, "postprocess", gcode, "-q"});
  EXPECT_EQ(pp.exit_code, 9) << pp.err;
  EXPECT_NE(pp.err.find("read-only"), std::string::npos) << pp.err;
  EXPECT_NE(pp.err.find(gcode), std::string::npos);
  EXPECT_EQ(read_text(gcode), read_text(raw_));
  fs::permissions(gcode, fs::perms::owner_write, fs::perm_options::add);
}

}  // namespace
}  // namespace rolypoly::postprocess
