// The reader against the real slicers: a 20 mm cube sliced by PrusaSlicer 2.5 and
// CuraEngine 4.13 on this machine, measured, and compared with the slicer's own totals and
// with the solid cube.
//
// What CuraEngine 4.13 needs on the command line: `-j fdmprinter.def.json` alone slices
// (every setting has a default_value there; CURA_ENGINE_SEARCH_PATH must list the
// definitions and extruders folders). Formulas are never evaluated, so the infill density
// is set through infill_line_distance = line width × 100 / density % (× 1 for lines).
// material_diameter given with -s before -l does not reach the extruder, whose E stays for
// the default 2.85 mm: measure Cura's files with 2.85. The real totals (;TIME:, ;Filament
// used:, Filament (mm^3)) are printed on stderr; the file keeps placeholders. The model
// lands with its STL origin at the bed centre (50, 50).

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "gcode/measure.h"

namespace rolypoly::gcode {
namespace {

namespace fs = std::filesystem;

const char* kCuraDefinitions = "/usr/share/cura/resources/definitions";
const char* kCuraExtruders = "/usr/share/cura/resources/extruders";

bool have_program(const char* name) {
  return std::system((std::string("command -v ") + name + " >/dev/null 2>&1").c_str()) == 0;
}

int run(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A closed, outward-oriented cube [-a, a]² × [0, 2a] as ASCII STL.
void write_cube_stl(const fs::path& path, double a) {
  std::ofstream out(path);
  const double x0 = -a, x1 = a, y0 = -a, y1 = a, z0 = 0, z1 = 2 * a;
  out << "solid cube\n";
  auto tri = [&](double ax, double ay, double az, double bx, double by, double bz, double cx,
                 double cy, double cz) {
    out << " facet normal 0 0 0\n  outer loop\n";
    out << "   vertex " << ax << ' ' << ay << ' ' << az << "\n";
    out << "   vertex " << bx << ' ' << by << ' ' << bz << "\n";
    out << "   vertex " << cx << ' ' << cy << ' ' << cz << "\n";
    out << "  endloop\n endfacet\n";
  };
  auto quad = [&](double p[4][3]) {
    tri(p[0][0], p[0][1], p[0][2], p[1][0], p[1][1], p[1][2], p[2][0], p[2][1], p[2][2]);
    tri(p[0][0], p[0][1], p[0][2], p[2][0], p[2][1], p[2][2], p[3][0], p[3][1], p[3][2]);
  };
  double bottom[4][3] = {{x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0}};
  double top[4][3] = {{x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}};
  double front[4][3] = {{x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}};
  double back[4][3] = {{x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0}};
  double left[4][3] = {{x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0}};
  double right[4][3] = {{x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}};
  quad(bottom), quad(top), quad(front), quad(back), quad(left), quad(right);
  out << "endsolid cube\n";
}

class GcodeSlicers : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rolypoly_gcode_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    stl_ = dir_ / "cube.stl";
    write_cube_stl(stl_, 10.0);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // PrusaSlicer with extra settings; the G-code path, or nullopt on failure.
  std::optional<fs::path> prusa(const std::string& name, const std::string& settings) {
    const fs::path out = dir_ / (name + ".gcode");
    const int rc = run("prusa-slicer --export-gcode " + settings + " -o '" + out.string() + "' '" +
                       stl_.string() + "' > '" + (dir_ / (name + ".log")).string() + "' 2>&1");
    EXPECT_EQ(rc, 0) << read_text(dir_ / (name + ".log"));
    if (rc != 0) return std::nullopt;
    return out;
  }

  struct CuraRun {
    fs::path gcode;
    std::string log;  // stderr: the real header and totals
  };
  std::optional<CuraRun> cura(const std::string& name, const std::string& settings) {
    const fs::path out = dir_ / (name + ".gcode");
    const fs::path log = dir_ / (name + ".log");
    const std::string cmd = std::string("CURA_ENGINE_SEARCH_PATH=") + kCuraDefinitions + ":" +
                            kCuraExtruders + " CuraEngine slice -v -j " + kCuraDefinitions +
                            "/fdmprinter.def.json " + settings + " -l '" + stl_.string() +
                            "' -o '" + out.string() + "' > '" + log.string() + "' 2>&1";
    const int rc = run(cmd);
    EXPECT_EQ(rc, 0) << cmd;
    if (rc != 0) return std::nullopt;
    return CuraRun{out, read_text(log)};
  }

  fs::path dir_, stl_;
};

ExtrusionReport measure_ok(const fs::path& p, ReadOptions options = {}) {
  auto r = measure_gcode(p, options);
  EXPECT_TRUE(r.ok()) << (r.ok() ? std::string() : r.error().describe());
  return r.ok() ? *r : ExtrusionReport{};
}

// A number after `key` in text, e.g. "Filament (mm^3): 4554".
std::optional<double> number_after(const std::string& text, const std::string& key) {
  const std::size_t at = text.rfind(key);
  if (at == std::string::npos) return std::nullopt;
  return std::strtod(text.c_str() + at + key.size(), nullptr);
}

double deposited_filament_mm(const ExtrusionReport& r) {
  return r.model_total.filament_mm + r.excluded_total.filament_mm;
}

#define SKIP_WITHOUT(program) \
  if (!have_program(program)) GTEST_SKIP() << program " is not installed"

constexpr double kSolidCube = 20.0 * 20.0 * 20.0;

TEST_F(GcodeSlicers, PrusaSlicerCubeMatchesItsFooterAndCentre) {
  SKIP_WITHOUT("prusa-slicer");
  const auto path = prusa("cube20",
                          "--fill-density 20% --perimeters 2 --skirts 0 "
                          "--layer-height 0.2 --first-layer-height 0.2");
  ASSERT_TRUE(path);
  const ExtrusionReport r = measure_ok(*path);
  EXPECT_EQ(r.slicer, "PrusaSlicer 2.5.0");
  EXPECT_EQ(r.filament_diameter_source, "file");
  EXPECT_DOUBLE_EQ(r.filament_diameter_mm, 1.75);
  EXPECT_EQ(r.layers, 100u);
  ASSERT_TRUE(r.footer_filament_mm && r.footer_filament_cm3 && r.estimated_time_s);
  EXPECT_NEAR(deposited_filament_mm(r) / *r.footer_filament_mm, 1.0, 1e-3);
  EXPECT_NEAR(r.model_total.volume.zeroth / (*r.footer_filament_cm3 * 1000.0), 1.0, 0.01);
  EXPECT_EQ(r.excluded_total.moves, 0u);
  // PrusaSlicer centres the object on its 200 × 200 bed.
  const Vec3 c = r.model_total.volume.centroid();
  EXPECT_NEAR(c.x(), 100.0, 0.3);
  EXPECT_NEAR(c.y(), 100.0, 0.3);
  EXPECT_NEAR(c.z(), 10.0, 0.3);
  // The beads' centre is half a 0.2 mm layer below the nozzle path.
  ReadOptions beads;
  beads.bead_below_nozzle = true;
  EXPECT_NEAR(c.z() - measure_ok(*path, beads).model_total.volume.centroid().z(), 0.1, 1e-3);
  // 20 % sparse: well below the solid cube, above its shell.
  EXPECT_LT(r.model_total.volume.zeroth, 0.6 * kSolidCube);
  EXPECT_GT(r.model_total.volume.zeroth, 0.2 * kSolidCube);
  const auto& sparse = r.by_class[static_cast<std::size_t>(FeatureClass::kSparseInfill)];
  EXPECT_GT(sparse.volume.zeroth, 0.0);
}

TEST_F(GcodeSlicers, PrusaSlicerSkirtAndBrimAreExcluded) {
  SKIP_WITHOUT("prusa-slicer");
  const auto bare = prusa("bare", "--fill-density 20% --skirts 0");
  const auto framed = prusa("framed", "--fill-density 20% --skirts 2 --brim-width 4");
  ASSERT_TRUE(bare && framed);
  const ExtrusionReport a = measure_ok(*bare), b = measure_ok(*framed);
  const auto& skirt = b.by_class[static_cast<std::size_t>(FeatureClass::kSkirtBrim)];
  EXPECT_GT(skirt.volume.zeroth, 50.0);
  EXPECT_NEAR(b.excluded_total.volume.zeroth, skirt.volume.zeroth, 1e-9);
  EXPECT_NEAR(b.model_total.volume.zeroth / a.model_total.volume.zeroth, 1.0, 0.01);
  EXPECT_NEAR(deposited_filament_mm(b) / *b.footer_filament_mm, 1.0, 1e-3);
}

TEST_F(GcodeSlicers, PrusaSlicerFullInfillIsNearlyTheSolidCube) {
  SKIP_WITHOUT("prusa-slicer");
  const auto path =
      prusa("solid",
            "--fill-density 100% --fill-pattern rectilinear --skirts 0 --layer-height 0.2 "
            "--first-layer-height 0.2");
  ASSERT_TRUE(path);
  const ExtrusionReport r = measure_ok(*path);
  EXPECT_NEAR(r.model_total.volume.zeroth / kSolidCube, 1.0, 0.10);
  EXPECT_NEAR(r.model_total.volume.zeroth / (*r.footer_filament_cm3 * 1000.0), 1.0, 0.01);
}

TEST_F(GcodeSlicers, PrusaSlicerRelativeVolumetricFirmwareRetraction) {
  SKIP_WITHOUT("prusa-slicer");
  const auto plain = prusa("plain", "--fill-density 20% --skirts 0");
  const auto odd = prusa("odd",
                         "--fill-density 20% --skirts 0 --use-relative-e-distances "
                         "--layer-gcode \"G92 E0\" --use-volumetric-e "
                         "--use-firmware-retraction");
  const auto wiping = prusa("wiping", "--fill-density 20% --skirts 0 --wipe");
  ASSERT_TRUE(plain && odd && wiping);
  const ExtrusionReport a = measure_ok(*plain), b = measure_ok(*odd), w = measure_ok(*wiping);
  EXPECT_TRUE(b.volumetric);
  EXPECT_GT(b.non_depositing.firmware_retracts, 10u);
  EXPECT_GT(w.non_depositing.wipes, 10u);
  for (const ExtrusionReport* r : {&a, &b, &w}) {
    EXPECT_NEAR(deposited_filament_mm(*r) / *r->footer_filament_mm, 1.0, 1e-3);
    EXPECT_NEAR(r->model_total.volume.zeroth / a.model_total.volume.zeroth, 1.0, 1e-3);
  }
}

TEST_F(GcodeSlicers, PrusaSlicerObjectLabelsSplitCopies) {
  SKIP_WITHOUT("prusa-slicer");
  const auto path = prusa("copies",
                          "--gcode-label-objects --duplicate 2 --fill-density 20% "
                          "--skirts 0");
  ASSERT_TRUE(path);
  const ExtrusionReport r = measure_ok(*path);
  ASSERT_EQ(r.by_object_and_feature.size(), 2u);
  double volumes[2] = {0, 0};
  Vec3 centres[2];
  int k = 0;
  for (const auto& [object, features] : r.by_object_and_feature) {
    mass::Moments m;
    for (const auto& [feature, t] : features) {
      if (is_model(classify_feature(feature))) m += t.volume;
    }
    volumes[k] = m.zeroth;
    centres[k] = m.centroid();
    ++k;
  }
  EXPECT_NEAR(volumes[0] / volumes[1], 1.0, 0.01);
  EXPECT_NEAR(volumes[0] + volumes[1], r.model_total.volume.zeroth, 1e-6);
  // The two copies sit side by side, symmetric about the bed centre.
  EXPECT_NEAR((centres[0] + centres[1]).x() / 2, 100.0, 0.3);
  EXPECT_NEAR((centres[0] + centres[1]).y() / 2, 100.0, 0.3);
  EXPECT_GT((centres[0] - centres[1]).norm(), 20.0);
}

TEST_F(GcodeSlicers, RegionsOfTheCubeShareItsMaterial) {
  SKIP_WITHOUT("prusa-slicer");
  const auto path = prusa("halves", "--fill-density 20% --skirts 0");
  ASSERT_TRUE(path);
  ReadOptions o;
  // Two halves of the cube across x = 100 (PrusaSlicer centres it there), and a box above
  // the top that nothing reaches.
  o.region_of = box_classifier({{Vec3(80, 80, -1), Vec3(100, 120, 30), 0},
                                {Vec3(100, 80, -1), Vec3(120, 120, 30), 1},
                                {Vec3(80, 80, 30), Vec3(120, 120, 40), 2}});
  const ExtrusionReport r = measure_ok(*path, o);
  ASSERT_EQ(r.by_region.size(), 2u);  // region 2 never received material
  const double left = model_sum(r.by_region[0]).volume.zeroth;
  const double right = model_sum(r.by_region[1]).volume.zeroth;
  EXPECT_NEAR(left / right, 1.0, 0.03);
  EXPECT_NEAR(left + right, r.model_total.volume.zeroth, 1e-6 * r.model_total.volume.zeroth);
  EXPECT_NEAR(model_sum(r.outside_regions).volume.zeroth, 0.0, 1e-9);
  const auto sparse = static_cast<std::size_t>(FeatureClass::kSparseInfill);
  EXPECT_NEAR(r.by_region[0][sparse].volume.zeroth / r.by_region[1][sparse].volume.zeroth, 1.0,
              0.05);
  EXPECT_LT(model_sum(r.by_region[0]).volume.centroid().x(), 100.0);
  EXPECT_GT(model_sum(r.by_region[1]).volume.centroid().x(), 100.0);
}

TEST_F(GcodeSlicers, CuraEngineCubeMatchesItsTotalsAndCentre) {
  SKIP_WITHOUT("CuraEngine");
  // Lines at 20 %: 0.4 mm × 100 / 20.
  const auto run = cura("cura20",
                        "-s infill_pattern=lines -s infill_line_distance=2 "
                        "-s adhesion_type=skirt");
  ASSERT_TRUE(run);
  ReadOptions o;
  o.filament_diameter_mm = 2.85;
  const ExtrusionReport r = measure_ok(run->gcode, o);
  EXPECT_EQ(r.slicer, "Cura_SteamEngine 4.13.0");
  EXPECT_EQ(r.flavor, "Marlin");
  EXPECT_GT(r.layers, 100u);
  const auto volume_mm3 = number_after(run->log, "Filament (mm^3):");
  const auto used_m = number_after(run->log, ";Filament used:");
  ASSERT_TRUE(volume_mm3 && used_m);
  // Cura's totals leave out its start code, which primes 3 mm at the home position (a blob,
  // before any label): compare what follows it.
  const auto& start = r.by_class[static_cast<std::size_t>(FeatureClass::kUnlabelled)];
  EXPECT_NEAR(start.filament_mm, 3.0, 1e-6);
  const double total = r.model_total.volume.zeroth + r.excluded_total.volume.zeroth;
  EXPECT_NEAR((total - start.volume.zeroth) / *volume_mm3, 1.0, 1e-3);
  EXPECT_NEAR((deposited_filament_mm(r) - start.filament_mm) / (*used_m * 1000.0), 1.0, 1e-3);
  const auto& skirt = r.by_class[static_cast<std::size_t>(FeatureClass::kSkirtBrim)];
  EXPECT_GT(skirt.volume.zeroth, 0.0);
  EXPECT_TRUE(r.by_object_and_feature.count(stl_.string()));  // ;MESH: is the path given
  const Vec3 c = r.model_total.volume.centroid();
  EXPECT_NEAR(c.x(), 50.0, 0.3);
  EXPECT_NEAR(c.y(), 50.0, 0.3);
  EXPECT_NEAR(c.z(), 10.0, 0.3);
}

TEST_F(GcodeSlicers, CuraEngineFullInfillIsNearlyTheSolidCube) {
  SKIP_WITHOUT("CuraEngine");
  const auto run = cura("cura100",
                        "-s infill_pattern=lines -s infill_line_distance=0.4 "
                        "-s adhesion_type=none");
  ASSERT_TRUE(run);
  ReadOptions o;
  o.filament_diameter_mm = 2.85;
  const ExtrusionReport r = measure_ok(run->gcode, o);
  EXPECT_NEAR(r.model_total.volume.zeroth / kSolidCube, 1.0, 0.10);
  EXPECT_NEAR(r.model_total.volume.zeroth / *number_after(run->log, "Filament (mm^3):"), 1.0, 1e-3);
}

TEST_F(GcodeSlicers, CuraEngineVolumetricFlavourAgreesWithMarlin) {
  SKIP_WITHOUT("CuraEngine");
  const std::string common =
      "-s infill_pattern=lines -s infill_line_distance=2 "
      "-s adhesion_type=none ";
  const auto marlin = cura("marlin", common);
  const auto ulti = cura("ulti", common +
                                     "-s machine_gcode_flavor=UltiGCode "
                                     "-s machine_firmware_retract=true");
  ASSERT_TRUE(marlin && ulti);
  ReadOptions o;
  o.filament_diameter_mm = 2.85;
  const ExtrusionReport m = measure_ok(marlin->gcode, o);
  const ExtrusionReport u = measure_ok(ulti->gcode);  // volumetric: no diameter needed
  EXPECT_EQ(u.flavor, "UltiGCode");
  EXPECT_TRUE(u.volumetric);
  EXPECT_GT(u.non_depositing.firmware_retracts, 0u);
  EXPECT_NEAR(u.model_total.volume.zeroth / m.model_total.volume.zeroth, 1.0, 1e-3);
  EXPECT_NEAR((u.model_total.volume.centroid() - m.model_total.volume.centroid()).norm(), 0.0,
              0.01);
}

}  // namespace
}  // namespace rolypoly::gcode
