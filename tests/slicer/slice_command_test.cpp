// rolypoly slice end to end: a design of the bundled example, sliced by the real
// PrusaSlicer and CuraEngine, and the G-code read back per design region: each region's
// deposited sparse infill against the design's prediction (volume fraction × the region's
// sparse-infill volume), and the dense region denser than the sparse one.
#include <fmt/core.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "gcode/measure.h"
#include "mesh/write_stl.h"
#include "print_model/profiles.h"
#include "slicer/design_folder.h"
#include "slicer/prusa_project.h"
#include "slicer/slice_job.h"
#include "slicer/slicer_test_support.h"
#include "support/run_command.h"
#include "support/solids.h"

namespace rolypoly::slicer {
namespace {

namespace fs = std::filesystem;
using namespace test_support;
using nlohmann::json;

const std::string kCli = ROLYPOLY_CLI_PATH;

json read_design(const std::string& folder) {
  return json::parse(read_text(fs::path(folder) / "design.json"));
}
const fs::path kExample = fs::path(ROLYPOLY_SOURCE_DIR) / "examples" / "spot.stl";

// One design shared by the suite: spot, 40 mm tall, the default 0.2 mm profile.
class SliceCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>();
    const test::CommandResult r = test::run_command(
        {kCli, "design", kExample.string(), "--up", "+y", "--height", "40", "-o", folder(), "-q"});
    design_ok_ = r.exit_code == 0;
    design_log_ = r.err + r.out;
  }
  static void TearDownTestSuite() { dir_.reset(); }
  void SetUp() override { ASSERT_TRUE(design_ok_) << design_log_; }

  static std::string folder() { return dir_->file("spot_toy"); }

  static std::unique_ptr<test::TempDir> dir_;
  static bool design_ok_;
  static std::string design_log_;
};
std::unique_ptr<test::TempDir> SliceCommand::dir_;
bool SliceCommand::design_ok_ = false;
std::string SliceCommand::design_log_;

struct RegionFigures {
  double nominal_percent = 0, fraction = 0, infill_volume_mm3 = 0;
  double predicted_mm3 = 0;  // fraction × infill volume + the anchors' share
  double sparse_mm3 = 0;     // deposited, sparse-infill class
  double infill_mm3 = 0;     // deposited, sparse + solid infill classes
};

// Deposits classified by the design's grid cells, through U's toy → plate map.
std::vector<RegionFigures> measure_regions(const fs::path& gcode, const json& d,
                                           std::optional<double> filament_mm = {}) {
  const json& g = d.at("grid");
  const Vec3 origin(g["origin_mm"][0], g["origin_mm"][1], g["origin_mm"][2]);
  const double cell = g["cell_mm"];
  const int nx = g["nx"], ny = g["ny"], nz = g["nz"];
  std::vector<int> level_of(static_cast<std::size_t>(nx) * ny * nz, -1);
  std::vector<RegionFigures> regions;
  for (const json& r : d.at("regions")) {
    for (std::size_t c : r.at("cells").get<std::vector<std::size_t>>())
      level_of.at(c) = static_cast<int>(regions.size());
    RegionFigures f;
    f.nominal_percent = r["nominal_infill_percent"];
    f.fraction = r["volume_fraction"];
    f.infill_volume_mm3 = r["infill_volume_mm3"];
    f.predicted_mm3 = f.fraction * f.infill_volume_mm3 + r.value("anchor_mm3", 0.0);
    regions.push_back(f);
  }
  // The plate map read here by hand, not by the record module.
  RigidTransform upper;
  for (const json& o : d.at("plate").at("objects"))
    if (o["name"] == "upper")
      for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) upper.rotation(i, k) = o["toy_to_plate"]["rotation"][i][k];
        upper.translation_mm[i] = o["toy_to_plate"]["translation_mm"][i];
      }
  gcode::ReadOptions options;
  options.filament_diameter_mm = filament_mm;
  options.bead_below_nozzle = true;
  options.region_step_mm = 0.25;
  options.region_of = [&](const Vec3& p) {
    const Vec3 q = (upper.apply_inverse(p) - origin) / cell;
    const int i = static_cast<int>(std::floor(q.x())), j = static_cast<int>(std::floor(q.y())),
              k = static_cast<int>(std::floor(q.z()));
    if (i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= nz) return -1;
    return level_of[i + static_cast<std::size_t>(nx) * (j + static_cast<std::size_t>(ny) * k)];
  };
  auto r = gcode::measure_gcode(gcode, options);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().describe());
  if (!r.ok()) return {};
  const auto sparse = static_cast<std::size_t>(gcode::FeatureClass::kSparseInfill);
  const auto solid = static_cast<std::size_t>(gcode::FeatureClass::kSolidInfill);
  for (std::size_t i = 0; i < regions.size() && i < r->by_region.size(); ++i) {
    regions[i].sparse_mm3 = r->by_region[i][sparse].volume.zeroth;
    regions[i].infill_mm3 = regions[i].sparse_mm3 + r->by_region[i][solid].volume.zeroth;
  }
  return regions;
}

void print_figures(const std::string& slicer, const std::vector<RegionFigures>& regions) {
  for (const RegionFigures& f : regions)
    std::printf(
        "[%s] region %.1f %%: infill volume %.0f mm³, predicted %.0f mm³, deposited sparse %.0f "
        "mm³ "
        "(%.3f of predicted), sparse+solid %.0f mm³ (%.3f of the region's infill volume)\n",
        slicer.c_str(), f.nominal_percent, f.infill_volume_mm3, f.predicted_mm3, f.sparse_mm3,
        f.predicted_mm3 > 0 ? f.sparse_mm3 / f.predicted_mm3 : 0.0, f.infill_mm3,
        f.infill_volume_mm3 > 0 ? f.infill_mm3 / f.infill_volume_mm3 : 0.0);
}

// Regions large enough to hold several infill lines (500 mm³ of infill volume or more):
// sparse ones (below 100 %) within 10 % of the prediction; solid ones within 15 %, their
// solid infill included (skins inside the region's cells count there too); and each such
// region denser per volume than the sparser one before it.
void check_regions(const std::vector<RegionFigures>& all) {
  std::vector<RegionFigures> regions;
  for (const RegionFigures& f : all)
    if (f.infill_volume_mm3 >= 500.0) regions.push_back(f);
  ASSERT_GE(regions.size(), 2u);
  for (const RegionFigures& f : regions) {
    if (f.nominal_percent < 100.0 - 1e-9)
      EXPECT_NEAR(f.sparse_mm3 / f.predicted_mm3, 1.0, 0.10)
          << "region " << f.nominal_percent << " %";
    else
      EXPECT_NEAR(f.infill_mm3 / f.predicted_mm3, 1.0, 0.15)
          << "region " << f.nominal_percent << " %";
  }
  for (std::size_t i = 1; i < regions.size(); ++i)
    EXPECT_GT(regions[i].infill_mm3 / regions[i].infill_volume_mm3,
              1.5 * regions[i - 1].infill_mm3 / regions[i - 1].infill_volume_mm3)
        << "levels " << regions[i - 1].nominal_percent << " and " << regions[i].nominal_percent;
}

const fs::path kProfiles = fs::path(ROLYPOLY_SOURCE_DIR) / "profiles";

// The real volume fraction a slicer's sparse infill has at a nominal density: a 20 mm
// cube sliced with the design's print profile, its sparse infill over the volume inside
// its shell (walls, top and bottom skins). A one-cube calibration, as `rolypoly calibrate`
// would do with more cubes.
double measured_fraction(SlicerKind kind, double nominal_percent, const test::TempDir& dir) {
  Plate plate;
  plate.print = *print_model::load_print(kProfiles / "print" / "standard_0.2mm.json");
  plate.printer = *print_model::load_printer(kProfiles / "printers" / "prusa_mk3s.json");
  PlateObject cube;
  cube.name = "cube";
  cube.mesh = test::box_mesh(Vec3(90, 90, 0), Vec3(110, 110, 20));
  cube.fill_percent = nominal_percent;
  plate.objects.push_back(cube);
  const auto gcode = slice_plate(kind, plate, dir, fmt::format("cube{}", nominal_percent));
  if (!gcode) return 0.0;
  gcode::ReadOptions o;
  if (kind == SlicerKind::kCuraEngine) o.filament_diameter_mm = 1.75;
  auto r = gcode::measure_gcode(*gcode, o);
  EXPECT_TRUE(r.ok());
  if (!r.ok()) return 0.0;
  const print_model::PrintProfile& p = plate.print;
  const double side = 20.0 - 2 * p.wall_thickness_mm();
  const double inside = side * side * (20.0 - p.top_thickness_mm() - p.bottom_thickness_mm());
  return r->by_class[static_cast<std::size_t>(gcode::FeatureClass::kSparseInfill)].volume.zeroth /
         inside;
}

// Calibrates the slicer at 10 % and 40 %, designs spot with that profile, slices the
// design with `rolypoly slice` and measures each region.
void design_slice_and_check(SlicerKind kind, const std::string& slicer_flag) {
  test::TempDir dir;
  const double f10 = measured_fraction(kind, 10, dir), f40 = measured_fraction(kind, 40, dir);
  ASSERT_GT(f10, 0.0);
  ASSERT_GT(f40, f10);
  std::printf("[%s] calibration cube: nominal 10 %% → %.4f, 40 %% → %.4f\n", slicer_flag.c_str(),
              f10, f40);
  const json profile = {{"kind", "density"},
                        {"name", slicer_flag + " gyroid, one-cube calibration (test)"},
                        {"measured", true},
                        {"slicer", slicer_flag},
                        {"pattern", "gyroid"},
                        {"points", json::array({json::array({0, 0.0}), json::array({10, f10}),
                                                json::array({40, f40}), json::array({100, 1.0})})}};
  json with_anchor = profile;
  // The cube measures fractions only; the anchors along the sparse areas' boundaries are the
  // shipped PrusaSlicer profile's, measured on Spot's U (docs/layer_model.md).
  if (kind == SlicerKind::kPrusaSlicer)
    with_anchor["anchor"] = json::parse(
        read_text(kProfiles / "density" / "prusaslicer_gyroid_0.4n_0.2l.json"))["anchor"];
  write_text(dir.file("profile.json"), with_anchor.dump());
  const std::string folder = dir.file("toy");
  const test::CommandResult d =
      test::run_command({kCli, "design", kExample.string(), "--up", "+y", "--height", "40",
                         "--density-profile", dir.file("profile.json"), "-o", folder, "-q"});
  ASSERT_EQ(d.exit_code, 0) << d.err;
  const std::string gcode = dir.file("toy.gcode");
  const test::CommandResult r =
      test::run_command({kCli, "slice", "--slicer", slicer_flag, folder, "-o", gcode, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<RegionFigures> regions =
      measure_regions(gcode, read_design(folder),
                      kind == SlicerKind::kCuraEngine ? std::optional<double>(1.75) : std::nullopt);
  print_figures(slicer_flag, regions);
  check_regions(regions);
}

TEST_F(SliceCommand, DesignFolderHasBothFlavoursAndTheRegionsJson) {
  for (const char* f : {"toy.3mf", "toy.cura.3mf", "regions/regions.json"})
    EXPECT_TRUE(fs::exists(fs::path(folder()) / f)) << f;
  const json d = read_design(folder());
  ASSERT_TRUE(d.contains("plate"));
  EXPECT_EQ(d["plate"]["objects"].size(), 2u);
  const json regions = json::parse(read_text(fs::path(folder()) / "regions/regions.json"));
  EXPECT_EQ(regions["regions"].size(), d["regions"].size());
  for (const json& r : regions["regions"])
    EXPECT_TRUE(fs::exists(fs::path(folder()) / r["file"].get<std::string>()));
  // The plate read back from the folder is the one written.
  auto plate = read_design_plate(folder());
  ASSERT_TRUE(plate.ok()) << plate.error().describe();
  EXPECT_EQ(plate->objects[0].modifiers.size() + 1, d["regions"].size());
  EXPECT_TRUE(check_fits_bed(*plate).ok());
}

TEST_F(SliceCommand, PrusaSlicerPutsTheDesignedInfillInEachRegion) {
  if (!have_program("prusa-slicer")) GTEST_SKIP() << "prusa-slicer is not installed";
  design_slice_and_check(SlicerKind::kPrusaSlicer, "prusa-slicer");
}

TEST_F(SliceCommand, CuraEnginePutsTheDesignedInfillInEachRegion) {
  if (!have_program("CuraEngine")) GTEST_SKIP() << "CuraEngine is not installed";
  design_slice_and_check(SlicerKind::kCuraEngine, "cura-engine");
}

// With the unmeasured (nominal) profile the regions still land where designed: the
// dense region is far denser per volume than the sparse one.
TEST_F(SliceCommand, NominalProfileDesignSlicesWithBothSlicers) {
  for (const auto& [flag, present] :
       {std::pair{std::string("prusa-slicer"), have_program("prusa-slicer")},
        std::pair{std::string("cura-engine"), have_program("CuraEngine")}}) {
    if (!present) continue;
    const std::string gcode = dir_->file(flag + ".gcode");
    const test::CommandResult r =
        test::run_command({kCli, "slice", "--slicer", flag, folder(), "-o", gcode, "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::vector<RegionFigures> regions =
        measure_regions(gcode, read_design(folder()),
                        flag == "cura-engine" ? std::optional<double>(1.75) : std::nullopt);
    print_figures(flag + ", nominal profile", regions);
    ASSERT_GE(regions.size(), 2u);
    EXPECT_GT(regions.back().infill_mm3 / regions.back().infill_volume_mm3,
              2.0 * regions.front().infill_mm3 / regions.front().infill_volume_mm3);
  }
}

TEST_F(SliceCommand, MissingSlicerBinaryNamesThePackage) {
  const test::CommandResult r =
      test::run_command({kCli, "slice", "--slicer", "prusa-slicer", folder(), "--program",
                         "/nonexistent/prusa-slicer"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("apt-get install"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("prusa-slicer"), std::string::npos) << r.err;
  const test::CommandResult c =
      test::run_command({kCli, "slice", "--slicer", "cura-engine", folder(), "--program",
                         "no-such-curaengine-binary"});
  EXPECT_EQ(c.exit_code, 3);
  EXPECT_NE(c.err.find("cura-engine"), std::string::npos) << c.err;
}

TEST_F(SliceCommand, FailingSlicerShowsItsStderr) {
  const std::string script = dir_->file("broken-slicer");
  write_text(script, "#!/bin/sh\necho 'error: this slicer is broken on purpose' >&2\nexit 4\n");
  ::chmod(script.c_str(), 0755);
  const test::CommandResult r =
      test::run_command({kCli, "slice", "--slicer", "prusa-slicer", folder(), "--program", script,
                         "-o", dir_->file("x.gcode")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("broken on purpose"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("exit code 4"), std::string::npos) << r.err;
}

TEST_F(SliceCommand, NotADesignFolderIsAnInputError) {
  test::TempDir empty;
  const test::CommandResult r =
      test::run_command({kCli, "slice", "--slicer", "cura-engine", empty.path()});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("design.json"), std::string::npos) << r.err;
  const test::CommandResult u =
      test::run_command({kCli, "slice", "--slicer", "simplify3d", folder()});
  EXPECT_EQ(u.exit_code, 2);
}

}  // namespace
}  // namespace rolypoly::slicer
