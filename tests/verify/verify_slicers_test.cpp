// rolypoly verify against the tests' own analysis (support/gcode_reference.h: its own reader,
// registration by a brute-force search, attribution by a section test) on the G-code of the
// real slicers as users make it: PrusaSlicer's built-in defaults (absolute E, 2 mm
// retraction), relative E, the plate arranged by the slicer, a 180 × 180 bed, OrcaSlicer's
// labels, CuraEngine at the design's 0.2 mm layers; and the G-code that does not print this
// design, refused with its cause: plain STLs without the modifiers, another design, Cura at
// 0.1 mm layers, a G-code post-processed for another design.
//
// One design of Spot (40 mm) for the suite; each G-code is sliced once, when a test first
// needs it.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>

#include "support/gcode_reference.h"
#include "support/moved_design.h"
#include "support/run_command.h"
#include "verify/verify.h"

namespace rolypoly::verify {
namespace {

namespace fs = std::filesystem;
const std::string kCli = ROLYPOLY_CLI_PATH;
const std::string kProfiles = std::string(ROLYPOLY_SOURCE_DIR) + "/profiles";

using test::have_program;
using test::read_text;

// The targets of docs/gcode_attribution.md against the independent analysis.
constexpr double kComMm = 0.02;  // toy centre of mass, sideways and height
constexpr double kMassFraction = 0.002;
constexpr double kMovedPlateMm = 0.05;  // an arranged plate against the unmoved one

class VerifySlicers : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>();
    folder_ = dir_->file("spot_toy");
    const std::string spot = std::string(ROLYPOLY_SOURCE_DIR) + "/examples/spot.stl";
    design_run_ = test::run_command({kCli, "design", spot, "--up", "+y", "--height", "40", "-o",
                                     folder_, "--profiles", kProfiles, "-q"});
  }
  static void TearDownTestSuite() {
    gcode_.clear();
    dir_.reset();
  }
  void SetUp() override { ASSERT_EQ(design_run_.exit_code, 0) << design_run_.err; }

  static std::string design() { return folder_ + "/design.json"; }

  // A G-code of the design by prusa-slicer with extra arguments, made once.
  static const std::string& prusa(const std::string& name, std::vector<std::string> extra,
                                  const std::string& input = "") {
    auto it = gcode_.find(name);
    if (it != gcode_.end()) return it->second;
    const std::string out = folder_ + "/" + name + ".gcode";
    std::vector<std::string> argv = {"prusa-slicer", "--export-gcode", "-o", out};
    argv.insert(argv.end(), extra.begin(), extra.end());
    if (input.empty()) argv.push_back(folder_ + "/toy.3mf");
    test::CommandResult r = test::run_command(argv);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return gcode_[name] = r.exit_code == 0 ? out : "";
  }
  static const std::string& defaults() { return prusa("defaults", {"--dont-arrange"}); }
  // The trap of docs/slicers.md ("Traps found with the real slicers"): with object labels, the
  // retraction that ends one object is written after the next object's label.
  static const std::string& labelled() {
    return prusa("labelled", {"--dont-arrange", "--gcode-label-objects"});
  }

  // The labelled G-code as OrcaSlicer writes its labels (; FEATURE:, unique label ids,
  // Klipper's EXCLUDE_OBJECT).
  static const std::string& orca() {
    auto it = gcode_.find("orca");
    if (it != gcode_.end()) return it->second;
    const std::map<std::string, std::string> names = {{"External perimeter", "Outer wall"},
                                                      {"Perimeter", "Inner wall"},
                                                      {"Overhang perimeter", "Overhang wall"},
                                                      {"Internal infill", "Sparse infill"},
                                                      {"Solid infill", "Internal solid infill"},
                                                      {"Top solid infill", "Top surface"},
                                                      {"Bridge infill", "Bridge"},
                                                      {"Gap fill", "Gap infill"},
                                                      {"Skirt/Brim", "Skirt"},
                                                      {"Custom", "Custom"}};
    std::istringstream in(read_text(labelled()));
    std::ostringstream out;
    std::map<std::string, int> ids;
    for (std::string line; std::getline(in, line);) {
      if (line.rfind(";TYPE:", 0) == 0) {
        auto n = names.find(line.substr(6));
        out << "; FEATURE: " << (n == names.end() ? line.substr(6) : n->second) << "\n";
      } else if (line.rfind("; printing object ", 0) == 0) {
        const std::string name = line.substr(18);
        const int id = ids.emplace(name, static_cast<int>(ids.size())).first->second;
        out << "; start printing object, unique label id: " << id
            << "\nEXCLUDE_OBJECT_START NAME=" << id << "\n";
      } else if (line.rfind("; stop printing object ", 0) == 0) {
        const int id = ids[line.substr(23)];
        out << "EXCLUDE_OBJECT_END NAME=" << id
            << "\n; stop printing object, unique label id: " << id << "\n";
      } else {
        out << line << "\n";
      }
    }
    const std::string path = folder_ + "/orca.gcode";
    std::ofstream(path) << out.str();
    return gcode_["orca"] = path;
  }

  // CuraEngine through rolypoly slice; `layer_mm` other than the design's goes through a
  // wrapper that changes the layer height on CuraEngine's command line, as Cura's "Fine"
  // profile would.
  static const std::string& cura(const std::string& layer_mm, const std::string& walls = "",
                                 const std::string& bottom = "") {
    const std::string name = "cura_" + layer_mm + (walls.empty() ? "" : "_walls" + walls) +
                             (bottom.empty() ? "" : "_bottom" + bottom);
    auto it = gcode_.find(name);
    if (it != gcode_.end()) return it->second;
    const std::string out = folder_ + "/" + name + ".gcode";
    std::vector<std::string> argv = {kCli,          "slice", folder_, "--slicer",
                                     "cura-engine", "-o",    out,     "-q"};
    if (layer_mm != "0.2" || !walls.empty() || !bottom.empty()) {
      const std::string wrapper = dir_->file(name + ".sh");
      std::ofstream w(wrapper);
      w << "#!/bin/bash\nargs=()\nfor a in \"$@\"; do\n  case \"$a\" in\n";
      if (layer_mm != "0.2")
        w << "    layer_height=*) a=layer_height=" << layer_mm << ";;\n"
          << "    layer_height_0=*) a=layer_height_0=" << layer_mm << ";;\n";
      // The parts' walls and skins, not the modifiers' (which have none).
      if (!walls.empty())
        w << "    wall_line_count=0) ;;\n    wall_line_count=*) a=wall_line_count=" << walls
          << ";;\n";
      if (!bottom.empty())
        w << "    bottom_layers=0) ;;\n    bottom_layers=*) a=bottom_layers=" << bottom << ";;\n";
      w << "  esac\n  args+=(\"$a\")\ndone\nexec CuraEngine \"${args[@]}\"\n";
      w.close();
      fs::permissions(wrapper, fs::perms::owner_all);
      argv.insert(argv.end(), {"--program", wrapper});
    }
    test::CommandResult r = test::run_command(argv);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return gcode_[name] = r.exit_code == 0 ? out : "";
  }

  // Another design: Spot at 45 mm, sliced.
  static const std::string& other_design_gcode() {
    auto it = gcode_.find("other");
    if (it != gcode_.end()) return it->second;
    const std::string other = dir_->file("spot45");
    const std::string spot = std::string(ROLYPOLY_SOURCE_DIR) + "/examples/spot.stl";
    test::CommandResult d = test::run_command({kCli, "design", spot, "--up", "+y", "--height", "45",
                                               "-o", other, "--profiles", kProfiles, "-q"});
    EXPECT_EQ(d.exit_code, 0) << d.err;
    const std::string out = other + "/toy.gcode";
    test::CommandResult r = test::run_command(
        {"prusa-slicer", "--export-gcode", "--dont-arrange", "-o", out, other + "/toy.3mf"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return gcode_["other"] = r.exit_code == 0 ? out : "";
  }

  // verify's command line on a G-code: exit code, stderr, and the JSON report if any.
  static test::CommandResult verify_cli(const std::string& gcode,
                                        std::vector<std::string> extra = {}) {
    std::vector<std::string> argv = {kCli, "verify", gcode, "--design", design(), "-q"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return test::run_command(argv);
  }

  // A slicer's G-code of this suite (never edited after it is made): its analyses are kept.
  static bool is_slice(const std::string& gcode) {
    for (const auto& [name, path] : gcode_)
      if (path == gcode) return true;
    return false;
  }

  static Result<test::ReferenceAnalysis> reference(const std::string& gcode,
                                                   std::optional<double> diameter = {}) {
    static std::map<std::string, Result<test::ReferenceAnalysis>> kept;
    const std::string key = gcode + "|" + std::to_string(diameter.value_or(0.0));
    if (auto it = kept.find(key); it != kept.end()) return it->second;
    auto parts = test::reference_parts_of_design(folder_);
    if (!parts) return parts.error();
    test::ReferenceOptions o;
    o.filament_diameter_mm = diameter;
    Result<test::ReferenceAnalysis> r = test::analyse_gcode_reference(gcode, *parts, o);
    if (is_slice(gcode)) kept.emplace(key, r);
    return r;
  }

  static Result<VerifyReport> verified(const std::string& gcode,
                                       std::optional<double> diameter = {}) {
    static std::map<std::string, Result<VerifyReport>> kept;
    const std::string key = gcode + "|" + std::to_string(diameter.value_or(0.0));
    if (auto it = kept.find(key); it != kept.end()) return it->second;
    static const Result<Design> d = load_design(design());
    if (!d) return d.error();
    VerifyOptions o;
    o.filament_diameter_mm = diameter;
    Result<VerifyReport> r = verify_print(gcode, *d, o);
    if (is_slice(gcode)) kept.emplace(key, r);
    return r;
  }

  // verify against the reference: per part mass, the toy's centre of mass and mass.
  static void expect_agrees(const std::string& gcode, std::optional<double> diameter = {}) {
    ASSERT_FALSE(gcode.empty());
    Result<VerifyReport> v = verified(gcode, diameter);
    ASSERT_TRUE(v) << v.error().describe();
    Result<test::ReferenceAnalysis> ref = reference(gcode, diameter);
    ASSERT_TRUE(ref) << ref.error().describe();
    const test::ReferencePart& u = *ref->part("upper");
    const test::ReferencePart& l = *ref->part("base");
    EXPECT_NEAR(v->upper.mass.mass_g, u.mass_g, kMassFraction * u.mass_g);
    EXPECT_NEAR(v->base.mass.mass_g, l.mass_g, kMassFraction * l.mass_g);
    EXPECT_NEAR(v->check.whole.mass_g, ref->toy_mass_g, kMassFraction * ref->toy_mass_g);
    const Vec3 c = v->check.whole.center_of_mass_mm;
    EXPECT_LT((c.head<2>() - ref->toy_com_mm.head<2>()).norm(), kComMm)
        << "verify " << c.transpose() << ", reference " << ref->toy_com_mm.transpose();
    EXPECT_NEAR(c.z(), ref->toy_com_mm.z(), kComMm);
    // U's own centre of mass (its turn is observed): every coordinate.
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(v->upper.mass.center_of_mass_mm[k], u.com_toy_mm[k], kComMm) << k;
    EXPECT_NEAR(v->base.mass.center_of_mass_mm.z(), l.com_toy_mm.z(), kComMm);
    std::printf(
        "  %s: verify (%.4f, %.4f, %.4f) mm %.4f g, reference (%.4f, %.4f, %.4f) mm %.4f g\n",
        fs::path(gcode).filename().c_str(), c.x(), c.y(), c.z(), v->check.whole.mass_g,
        ref->toy_com_mm.x(), ref->toy_com_mm.y(), ref->toy_com_mm.z(), ref->toy_mass_g);
  }

  static std::unique_ptr<test::TempDir> dir_;
  static std::string folder_;
  static test::CommandResult design_run_;
  static std::map<std::string, std::string> gcode_;
};
std::unique_ptr<test::TempDir> VerifySlicers::dir_;
std::string VerifySlicers::folder_;
test::CommandResult VerifySlicers::design_run_;
std::map<std::string, std::string> VerifySlicers::gcode_;

#define NEED_PRUSA() \
  if (!have_program("prusa-slicer")) GTEST_SKIP() << "prusa-slicer is not installed"

TEST_F(VerifySlicers, PrusaSlicerBuiltInDefaultsAgreeWithTheIndependentAnalysis) {
  NEED_PRUSA();
  expect_agrees(defaults());
  // Unmoved: found where design.json placed it.
  Result<VerifyReport> v = verified(defaults());
  ASSERT_TRUE(v);
  auto d = load_design(design());
  EXPECT_LT((v->upper_to_plate.translation_mm - d->record.plate->upper.toy_to_plate.translation_mm)
                .norm(),
            0.01);
  EXPECT_LT(
      (v->base_to_plate.translation_mm - d->record.plate->base.toy_to_plate.translation_mm).norm(),
      0.01);
  EXPECT_LT(v->upper.fit.rms_mm, 0.05);
}

TEST_F(VerifySlicers, ObjectLabelsAndTheRetractionAfterTheNextLabelChangeNothing) {
  NEED_PRUSA();
  expect_agrees(labelled());
  Result<VerifyReport> plain = verified(defaults()), with = verified(labelled());
  ASSERT_TRUE(plain && with);
  EXPECT_LT((plain->check.whole.center_of_mass_mm - with->check.whole.center_of_mass_mm).norm(),
            1e-3);
  EXPECT_NEAR(plain->check.whole.mass_g, with->check.whole.mass_g, 1e-4);
  // The labels are reported beside the parts, never used to attribute.
  EXPECT_EQ(with->upper.fit.object_labels.size(), 1u);
  EXPECT_EQ(with->base.fit.object_labels.size(), 1u);
}

TEST_F(VerifySlicers, RelativeEAgreesWithTheIndependentAnalysis) {
  NEED_PRUSA();
  const std::string& gcode = prusa(
      "relative_e", {"--dont-arrange", "--use-relative-e-distances", "--layer-gcode", "G92 E0"});
  ASSERT_NE(read_text(gcode).find("M83"), std::string::npos);
  expect_agrees(gcode);
  Result<VerifyReport> absolute = verified(defaults()), relative = verified(gcode);
  ASSERT_TRUE(absolute && relative);
  EXPECT_LT(
      (absolute->check.whole.center_of_mass_mm - relative->check.whole.center_of_mass_mm).norm(),
      0.005);
}

TEST_F(VerifySlicers, AnArrangedPlateGivesTheSameToyAsTheUnmovedOne) {
  NEED_PRUSA();
  const std::string& arranged = prusa("arranged", {});
  expect_agrees(arranged);
  Result<VerifyReport> moved = verified(arranged), unmoved = verified(defaults());
  ASSERT_TRUE(moved && unmoved);
  EXPECT_GT((moved->upper_to_plate.translation_mm - unmoved->upper_to_plate.translation_mm).norm(),
            1.0)
      << "the slicer did not move the parts: the test proves nothing";
  EXPECT_LT((moved->check.whole.center_of_mass_mm - unmoved->check.whole.center_of_mass_mm).norm(),
            kMovedPlateMm);
  EXPECT_NEAR(moved->check.whole.mass_g, unmoved->check.whole.mass_g,
              1e-3 * unmoved->check.whole.mass_g);
}

TEST_F(VerifySlicers, ASmallerBedGivesTheSameToy) {
  NEED_PRUSA();
  const std::string& mini = prusa("bed180", {"--bed-shape", "0x0,180x0,180x180,0x180"});
  expect_agrees(mini);
  Result<VerifyReport> moved = verified(mini), unmoved = verified(defaults());
  ASSERT_TRUE(moved && unmoved);
  EXPECT_LT((moved->check.whole.center_of_mass_mm - unmoved->check.whole.center_of_mass_mm).norm(),
            kMovedPlateMm);
}

TEST_F(VerifySlicers, OrcaSlicerLabelsGiveTheSameToy) {
  NEED_PRUSA();
  expect_agrees(orca());
  Result<VerifyReport> o = verified(orca()), p = verified(labelled());
  ASSERT_TRUE(o && p) << (o ? p.error().describe() : o.error().describe());
  EXPECT_LT((o->check.whole.center_of_mass_mm - p->check.whole.center_of_mass_mm).norm(), 1e-6);
  EXPECT_NEAR(o->check.whole.mass_g, p->check.whole.mass_g, 1e-9);
}

TEST_F(VerifySlicers, CuraEngineAtTheDesignsLayersAgrees) {
  if (!have_program("CuraEngine")) GTEST_SKIP() << "CuraEngine is not installed";
  const std::string& gcode = cura("0.2");
  ASSERT_FALSE(gcode.empty());
  expect_agrees(gcode, 1.75);  // rolypoly slice's filament, not written in Cura's G-code
  // Without the diameter, Cura's 2.85 mm default is assumed and found wrong by the walls.
  test::CommandResult r = verify_cli(gcode);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("--filament-diameter 1.75"), std::string::npos) << r.err;
}

TEST_F(VerifySlicers, CuraAtATenthOfAMillimetreIsRefusedNamingTheLayerHeight) {
  if (!have_program("CuraEngine")) GTEST_SKIP() << "CuraEngine is not installed";
  const std::string& gcode = cura("0.1");
  ASSERT_FALSE(gcode.empty());
  test::CommandResult r = verify_cli(gcode, {"--filament-diameter", "1.75"});
  EXPECT_EQ(r.exit_code, 3) << r.err << r.out;
  EXPECT_NE(r.err.find("0.10 mm layers; the design assumed 0.20 mm"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");  // no verdict on the wrong toy
}

TEST_F(VerifySlicers, CuraWithThreeWallsIsRefusedNamingTheWalls) {
  if (!have_program("CuraEngine")) GTEST_SKIP() << "CuraEngine is not installed";
  const std::string& gcode = cura("0.2", "3");
  ASSERT_FALSE(gcode.empty());
  test::CommandResult r = verify_cli(gcode, {"--filament-diameter", "1.75"});
  EXPECT_EQ(r.exit_code, 3) << r.err << r.out;
  EXPECT_NE(r.err.find("walls where the design assumed 2"), std::string::npos) << r.err;
}

TEST_F(VerifySlicers, PlainStlsWithoutTheModifiersAreRefused) {
  NEED_PRUSA();
  // --merge: without it, each STL is sliced on its own into the same -o file.
  const std::string& gcode =
      prusa("plain", {"--merge", folder_ + "/upper.stl", folder_ + "/base.stl"}, "plain");
  ASSERT_FALSE(gcode.empty());
  test::CommandResult r = verify_cli(gcode);
  EXPECT_EQ(r.exit_code, 3) << r.err << r.out;
  EXPECT_NE(r.err.find("slice toy.3mf"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not upper.stl"), std::string::npos) << r.err;
}

TEST_F(VerifySlicers, AnotherDesignsGcodeIsRefused) {
  NEED_PRUSA();
  const std::string& gcode = other_design_gcode();
  ASSERT_FALSE(gcode.empty());
  test::CommandResult r = verify_cli(gcode);
  EXPECT_EQ(r.exit_code, 3) << r.err << r.out;
  EXPECT_NE(r.err.find("U's outline"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("upper.stl"), std::string::npos) << r.err;
}

TEST_F(VerifySlicers, AGcodePostProcessedForAnotherDesignIsRefused) {
  NEED_PRUSA();
  // The same toy designed again with another setting: its record differs in one field.
  const std::string again = dir_->file("again");
  fs::create_directories(again);
  for (const char* f : {"upper.stl", "base.stl"}) fs::copy_file(folder_ + "/" + f, again + "/" + f);
  nlohmann::json record = nlohmann::json::parse(read_text(design()));
  record["settings"]["margin_limit"] = record["settings"]["margin_limit"].get<double>() - 0.01;
  std::ofstream(again + "/design.json") << record.dump(2);
  const std::string gcode = dir_->file("processed_for_again.gcode");
  fs::copy_file(defaults(), gcode);
  test::CommandResult pp = test::run_command(
      {kCli, "postprocess", gcode, "--design", again + "/design.json", "--max-lean", "30", "-q"});
  ASSERT_EQ(pp.exit_code, 0) << pp.err;
  const std::string processed = read_text(gcode);
  for (const char* cmd : {"verify", "postprocess"}) {
    test::CommandResult r = test::run_command({kCli, cmd, gcode, "--design", design(), "-q"});
    EXPECT_EQ(r.exit_code, 3) << cmd << ": " << r.err << r.out;
    EXPECT_NE(r.err.find("post-processed for another design"), std::string::npos) << r.err;
  }
  EXPECT_EQ(read_text(gcode), processed);
}

TEST_F(VerifySlicers, ALeaningToyGetsItsOwnVerdictWithLeanOffAxisAndMargin) {
  NEED_PRUSA();
  // The design with U 0.3 mm aside on its base (as a toy glued off its jig's cut-out): the
  // print of the unmoved design then sits about 0.17 mm off the axis of this one.
  const std::string leaning =
      test::design_with_upper_moved(folder_, dir_->file("leaning_design"), 0.3);
  auto verify_leaning = [&](std::vector<std::string> extra) {
    std::vector<std::string> argv = {kCli, "verify", defaults(), "--design", leaning, "-q"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return test::run_command(argv);
  };
  test::CommandResult r = verify_leaning({"--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const nlohmann::json& v = j["verdict"];
  ASSERT_GT(v["lean_deg"].get<double>(), 1.5) << "the toy does not lean: the test proves nothing";
  EXPECT_EQ(v["verdict"], "rights itself but leans");
  EXPECT_TRUE(v["leans"].get<bool>());
  EXPECT_GT(v["off_axis_mm"].get<double>(), 0.1);
  EXPECT_GT(v["margin_mm"].get<double>(), 0.0);
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  const std::string line = v["line"].get<std::string>();
  for (const char* part : {"lean ", "mm off the axis", "margin "})
    EXPECT_NE(line.find(part), std::string::npos) << line;
  test::CommandResult lenient = verify_leaning({"--json", "--max-lean", "30"});
  EXPECT_EQ(nlohmann::json::parse(lenient.out)["verdict"]["verdict"], "rights itself");
  // postprocess fails the export (exit 5) and leaves the file as it was.
  const std::string gcode = dir_->file("leaning.gcode");
  fs::copy_file(defaults(), gcode, fs::copy_options::overwrite_existing);
  test::CommandResult pp =
      test::run_command({kCli, "postprocess", gcode, "--design", leaning, "--no-correct", "-q"});
  EXPECT_EQ(pp.exit_code, 5) << pp.err;
  EXPECT_NE(pp.err.find("rights itself but leans"), std::string::npos) << pp.err;
  EXPECT_EQ(read_text(gcode), read_text(defaults()));
}

TEST_F(VerifySlicers, PostprocessNeverMovesTheToyFurtherOffTheAxis) {
  NEED_PRUSA();
  for (const std::string* source : {&defaults(), &prusa("arranged", {})}) {
    const std::string gcode = dir_->file("pp_" + fs::path(*source).filename().string());
    fs::copy_file(*source, gcode, fs::copy_options::overwrite_existing);
    Result<VerifyReport> before = verified(gcode);
    ASSERT_TRUE(before);
    test::CommandResult pp = test::run_command(
        {kCli, "postprocess", gcode, "--design", design(), "--max-lean", "30", "--json", "-q"});
    ASSERT_EQ(pp.exit_code, 0) << pp.err;
    const nlohmann::json j = nlohmann::json::parse(pp.out);
    Result<VerifyReport> after = verified(gcode);
    ASSERT_TRUE(after) << after.error().describe();
    EXPECT_LE(after->check.off_axis_mm, before->check.off_axis_mm + 1e-6) << j.dump(2);
    EXPECT_LE(after->check.whole.center_of_mass_mm.z(),
              before->check.whole.center_of_mass_mm.z() + 1e-3);
    // The independent analysis sees the same improvement.
    Result<test::ReferenceAnalysis> ref_before = reference(*source), ref_after = reference(gcode);
    ASSERT_TRUE(ref_before && ref_after);
    EXPECT_LE(ref_after->toy_com_mm.head<2>().norm(),
              ref_before->toy_com_mm.head<2>().norm() + 1e-3);
    std::printf("  %s: off axis %.4f -> %.4f mm (reference %.4f -> %.4f mm)\n",
                fs::path(gcode).filename().c_str(), before->check.off_axis_mm,
                after->check.off_axis_mm, ref_before->toy_com_mm.head<2>().norm(),
                ref_after->toy_com_mm.head<2>().norm());
  }
}

}  // namespace
}  // namespace rolypoly::verify
