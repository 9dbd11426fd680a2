// A weight pocket on the real thing: spot (80 mm) designed with a 12.7 mm steel ball, sliced by
// the real prusa-slicer (skipped when absent). The cavity must really be empty in the G-code,
// the pause goes before the layer that closes it, and verify counts the weight.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "gcode/measure.h"
#include "gcode/pause_insert.h"
#include "mass/mass_properties.h"
#include "mesh/mesh_reader.h"
#include "mesh/validate.h"
#include "support/run_command.h"
#include "verify/verify.h"

namespace rolypoly::verify {
namespace {

namespace fs = std::filesystem;
const std::string kCli = ROLYPOLY_CLI_PATH;

using record::DesignRecord;
using record::parse_design_record;
using test::have_program;

std::string read_text(const fs::path& p) { return test::read_text(p.string()); }

class WeightPocketPrusaSlicer : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>();
    const std::string spot = std::string(ROLYPOLY_SOURCE_DIR) + "/examples/spot.stl";
    folder_ = dir_->file("spot_ball");
    test::CommandResult d = test::run_command(
        {kCli, "design", spot, "--up", "+y", "--height", "80", "-o", folder_, "--weight-pocket",
         "steel-ball:12.7", "--profiles", std::string(ROLYPOLY_SOURCE_DIR) + "/profiles", "-q"});
    design_ok_ = d.exit_code == 0;
    design_err_ = d.err;
    if (!design_ok_ || !have_program("prusa-slicer")) return;
    gcode_ = folder_ + "/toy.gcode";
    test::CommandResult s = test::run_command(
        {"prusa-slicer", "--export-gcode", "--dont-arrange", "-o", gcode_, folder_ + "/toy.3mf"});
    if (s.exit_code != 0) gcode_.clear();
  }
  static void TearDownTestSuite() { dir_.reset(); }

  void SetUp() override { ASSERT_TRUE(design_ok_) << design_err_; }
  void need_gcode() {
    if (!have_program("prusa-slicer")) GTEST_SKIP() << "prusa-slicer is not installed";
    ASSERT_FALSE(gcode_.empty()) << "prusa-slicer failed";
  }
  static nlohmann::json doc() { return nlohmann::json::parse(read_text(folder_ + "/design.json")); }
  static Result<DesignRecord> record() {
    return record::read_design_record(folder_ + "/design.json");
  }
  static Result<Design> loaded() { return load_design(folder_ + "/design.json"); }

  static std::unique_ptr<test::TempDir> dir_;
  static std::string folder_, gcode_, design_err_;
  static bool design_ok_;
};
std::unique_ptr<test::TempDir> WeightPocketPrusaSlicer::dir_;
std::string WeightPocketPrusaSlicer::folder_, WeightPocketPrusaSlicer::gcode_,
    WeightPocketPrusaSlicer::design_err_;
bool WeightPocketPrusaSlicer::design_ok_ = false;

TEST_F(WeightPocketPrusaSlicer, DesignRecordHasThePocketAndItsClosingLayer) {
  const nlohmann::json d = doc();
  const nlohmann::json& w = d.at("weight_pocket");
  ASSERT_FALSE(w.is_null());
  EXPECT_EQ(w.at("kind"), "steel-ball");
  EXPECT_NEAR(w.at("weight_mass_g").get<double>(), 8.4194, 1e-4);
  EXPECT_DOUBLE_EQ(w.at("diameter_mm").get<double>(), 12.7);
  EXPECT_EQ(w.at("pause_gcode"), "M601");  // prusa_mk3s
  const double h = d.at("base").at("height_mm").get<double>();
  const double bottom = w.at("cavity").at("bounds_min_mm").at(2).get<double>();
  const double top = w.at("cavity").at("bounds_max_mm").at(2).get<double>();
  EXPECT_NEAR(top - bottom, 13.0, 1e-9);
  EXPECT_NEAR(w.at("closing_plate_z_mm").get<double>(), h - bottom, 1e-9);
  EXPECT_GE(bottom, 1.0);          // the wall under it
  EXPECT_LE(top + 1.0, h + 1e-9);  // and over it
  Result<DesignRecord> r = record();
  ASSERT_TRUE(r) << r.error().describe();
  ASSERT_TRUE(r->weight_pocket);
  EXPECT_NEAR(r->weight_pocket->bottom_z_mm, bottom, 1e-12);
  EXPECT_NEAR(r->weight_pocket->weight.mass_g(), 8.4194, 1e-4);
  EXPECT_EQ(r->settings.printer.pause_gcode, "M601");
}

TEST_F(WeightPocketPrusaSlicer, BaseStlIsAClosedSolidWithTheVoid) {
  Result<mesh::TriangleMesh> base = mesh::read_mesh(folder_ + "/base.stl");
  ASSERT_TRUE(base);
  const mesh::ValidatedMesh v = mesh::validate_and_repair(std::move(*base));
  EXPECT_TRUE(v.report.is_solid) << v.report.reason;
  EXPECT_EQ(v.report.shells, 2u);
  const nlohmann::json d = doc();
  const double a = d.at("base").at("a_per_mm").get<double>(),
               r = d.at("base").at("radius_mm").get<double>();
  const double rc = d.at("weight_pocket").at("cavity").at("radius_mm").get<double>();
  // Paraboloid ½πa r⁴ less the cavity (no peg on this spot), to the tessellation's 0.1 %.
  const double expected = 0.5 * M_PI * a * std::pow(r, 4) - M_PI * rc * rc * 13.0;
  EXPECT_NEAR(mass::solid_moments(v.mesh).zeroth, expected, 1e-3 * expected);
  EXPECT_NEAR(d.at("base").at("volume_mm3").get<double>(), mass::solid_moments(v.mesh).zeroth,
              1e-6 * expected);
}

TEST_F(WeightPocketPrusaSlicer, TheGcodeLeavesTheCavityEmptyAndClosesIt) {
  need_gcode();
  const nlohmann::json d = doc();
  RigidTransform base_map;
  for (const auto& o : d.at("plate").at("objects"))
    if (o.at("name") == "base")
      for (int i = 0; i < 3; ++i)
        base_map.translation_mm[i] = o.at("toy_to_plate").at("translation_mm").at(i);
  const double rc = d.at("weight_pocket").at("cavity").at("radius_mm").get<double>();
  const double h = d.at("base").at("height_mm").get<double>();
  const double roof = d.at("weight_pocket").at("closing_plate_z_mm").get<double>();
  const double floor =
      h - d.at("weight_pocket").at("cavity").at("bounds_max_mm").at(2).get<double>();
  const Vec2 axis = base_map.translation_mm.head<2>();
  gcode::ReadOptions options;
  options.max_regions = 3;
  // Deposits (at the nozzle, the layer's top) well inside the cavity's circle: 0 under it,
  // 1 at its layers, 2 over it. Layer tops: a layer whose slice plane (half a layer down) is
  // in the cavity is printed open.
  options.region_of = [=](const Vec3& p) {
    if ((p.head<2>() - axis).norm() > rc - 0.5 || p.z() > h + 0.05) return -1;
    if (p.z() < floor + 0.05) return 0;
    if (p.z() < roof + 0.05) return 1;
    return 2;
  };
  Result<gcode::ExtrusionReport> x = gcode::measure_gcode(gcode_, options);
  ASSERT_TRUE(x) << x.error().describe();
  ASSERT_EQ(x->by_region.size(), 3u);
  const double under = gcode::model_sum(x->by_region[0]).volume.zeroth;
  const double inside = gcode::model_sum(x->by_region[1]).volume.zeroth;
  const double over = gcode::model_sum(x->by_region[2]).volume.zeroth;
  // Solid layers of 0.2 mm over the disc of radius rc − 0.5 (≈ 24 mm³ each): the wall's 5
  // layers under the cavity, and every layer from the roof to L's top over it.
  const double disc_layer_mm3 = M_PI * (rc - 0.5) * (rc - 0.5) * 0.2;
  EXPECT_GT(under, 0.8 * disc_layer_mm3 * std::round(floor / 0.2));
  EXPECT_GT(over, 0.8 * disc_layer_mm3 * std::floor((h - roof) / 0.2));
  EXPECT_LT(inside, 1.0) << "material inside the cavity";
}

TEST_F(WeightPocketPrusaSlicer, ThePauseGoesBeforeTheFirstLayerOverTheRoof) {
  need_gcode();
  Result<DesignRecord> r = record();
  ASSERT_TRUE(r);
  const double roof = r->weight_pocket->closing_plate_z_mm(r->base.shape);
  gcode::PauseSpec spec{roof, r->settings.printer.pause_gcode, "12.7 mm steel ball, 8.42 g"};
  gcode::PauseResult result;
  Result<std::string> out = gcode::insert_pause(read_text(gcode_), spec, &result);
  ASSERT_TRUE(out) << out.error().describe();
  EXPECT_TRUE(result.inserted);
  EXPECT_GT(result.layer_z_mm, roof);
  EXPECT_LE(result.layer_z_mm, roof + 0.2 + 1e-6);
  const std::size_t block = out->find(std::string(gcode::kPauseMarker));
  ASSERT_NE(block, std::string::npos);
  EXPECT_NE(out->find("M601\n; rolypoly: end of pause\n;LAYER_CHANGE\n", block), std::string::npos);
}

TEST_F(WeightPocketPrusaSlicer, VerifyCountsTheWeightThatIsNotInTheGcode) {
  need_gcode();
  Result<Design> loaded_design = loaded();
  ASSERT_TRUE(loaded_design) << loaded_design.error().describe();
  const DesignRecord* design = &loaded_design->record;
  gcode::ReadOptions options;
  Result<VerifyReport> with = verify_print(gcode_, *loaded_design, options);
  ASSERT_TRUE(with) << with.error().describe();
  Design no_ball = *loaded_design;
  no_ball.record.weight_pocket.reset();
  Result<VerifyReport> without = verify_print(gcode_, no_ball, options);
  ASSERT_TRUE(without) << without.error().describe();
  const double ball = design->weight_pocket->weight.mass_g();
  EXPECT_NEAR(with->check.base.mass_g, with->base.mass.mass_g + ball, 1e-9);
  // What L's G-code deposits compares with L's designed plastic, not with plastic and ball.
  const record::PartMass plastic = record::base_plastic(*design);
  EXPECT_NEAR(design->result.check.base.mass_g - plastic.mass_g, ball, 1e-9);
  EXPECT_NEAR(with->base.mass.mass_g, plastic.mass_g, 0.15 * plastic.mass_g);
  EXPECT_NEAR(with->base.mass.center_of_mass_mm.z(), plastic.center_of_mass_mm.z(), 0.8);
  EXPECT_NEAR(with->check.whole.mass_g - without->check.whole.mass_g, ball, 1e-9);
  EXPECT_LT(with->check.whole.center_of_mass_mm.z(),
            without->check.whole.center_of_mass_mm.z() - 0.5);
  EXPECT_TRUE(with->check.rights_itself()) << design::to_string(with->check.balance);
  EXPECT_NEAR(with->check.whole.center_of_mass_mm.z(),
              design->result.check.whole.center_of_mass_mm.z(), 2.0);
  bool noted = false;
  for (const std::string& n : with->notes)
    noted |= n.find("not in the G-code") != std::string::npos;
  EXPECT_TRUE(noted);
}

// rolypoly postprocess puts the pause in, once, with the report, and leaves the file alone
// when it rejects the toy or only checks.
TEST_F(WeightPocketPrusaSlicer, PostprocessInsertsThePauseOnceAndReportsIt) {
  need_gcode();
  const std::string gcode = dir_->file("pp.gcode");
  fs::copy_file(gcode_, gcode, fs::copy_options::overwrite_existing);
  const std::string design = folder_ + "/design.json";
  test::CommandResult check =
      test::run_command({kCli, "postprocess", gcode, "--design", design, "--check-only", "-q"});
  EXPECT_EQ(read_text(gcode), read_text(gcode_)) << "--check-only edited the file";
  test::CommandResult pp =
      test::run_command({kCli, "postprocess", gcode, "--design", design, "--max-lean", "30"});
  ASSERT_EQ(pp.exit_code, 0) << pp.err << pp.out;
  const std::string first = read_text(gcode);
  const std::size_t block = first.find(std::string(gcode::kPauseMarker));
  ASSERT_NE(block, std::string::npos);
  EXPECT_EQ(first.find(std::string(gcode::kPauseMarker), block + 1), std::string::npos);
  EXPECT_NE(first.find("M601\n; rolypoly: end of pause\n;LAYER_CHANGE\n", block),
            std::string::npos);
  EXPECT_NE(pp.err.find("M601 inserted before the layer at z"), std::string::npos) << pp.err;
  for (const fs::directory_entry& e : fs::directory_iterator(dir_->path()))
    EXPECT_EQ(e.path().filename().string().find(".rolypoly-pause"), std::string::npos)
        << "left a copy behind";
  // Twice: nothing changes.
  test::CommandResult again =
      test::run_command({kCli, "postprocess", gcode, "--design", design, "--max-lean", "30"});
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("already post-processed"), std::string::npos) << again.out;
  EXPECT_EQ(read_text(gcode), first);
}

TEST_F(WeightPocketPrusaSlicer, PostprocessOfGcodeWithoutTheCavityLayersLeavesItUnchanged) {
  need_gcode();
  // Only the first layers: nothing lies above the roof, so the pause has no place.
  const std::string full = read_text(gcode_);
  const std::size_t cut = full.find("\n;Z:5");
  ASSERT_NE(cut, std::string::npos);
  const std::string gcode = dir_->file("short.gcode");
  { std::ofstream(gcode, std::ios::binary) << full.substr(0, cut); }
  const std::string before = read_text(gcode);
  test::CommandResult pp =
      test::run_command({kCli, "postprocess", gcode, "--design", folder_ + "/design.json", "-q"});
  EXPECT_NE(pp.exit_code, 0);
  EXPECT_EQ(read_text(gcode), before);
}

}  // namespace
}  // namespace rolypoly::verify
