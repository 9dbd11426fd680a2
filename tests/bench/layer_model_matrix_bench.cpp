// The print model against the real slicers over the clean test meshes (issue 12's matrix):
// each of spot, homer, cactus, screwdriver, lion_vase and teapot_closed designed at 40, 80 and
// 120 mm without --slicer, sliced as designed (prusa-slicer on toy.3mf; CuraEngine through
// `rolypoly slice`), and measured by the tests' own G-code analysis (tests/support/
// gcode_reference: its own reader, registration by the mesh and attribution by nozzle
// position). One line per case on stdout: the as-sliced mass against design.json's, and the
// centre of mass's height and sideways distance from design.json's; the worst of each per
// slicer as counters. Figures, never pass/fail (tests/layer_model/ asserts the bounds on a
// subset); a case the design refuses is listed with its reason.
//
// ROLYPOLY_MATRIX_SLICERS (default "prusa-slicer cura-engine") and ROLYPOLY_MATRIX_SIZES
// (default "40 80 120") narrow it. Work goes to $ROLYPOLY_BENCH_CACHE/layer_model_matrix/.
// Run: build/tests/rolypoly_bench --benchmark_filter=LayerModelMatrix
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "bench/bench_files.h"
#include "record/design_record.h"
#include "support/gcode_reference.h"
#include "support/run_command.h"

namespace rolypoly {
namespace {

namespace fs = std::filesystem;

struct MeshCase {
  const char* file;
  const char* up;
};

constexpr MeshCase kMeshes[] = {{"spot.stl", "+y"},      {"homer.stl", "+y"},
                                {"cactus.stl", "+z"},    {"screwdriver.stl", "+z"},
                                {"lion_vase.stl", "+y"}, {"teapot_closed.stl", "+y"}};

std::vector<std::string> words(const char* env, const char* fallback) {
  const char* v = std::getenv(env);
  std::istringstream in(v != nullptr && *v != '\0' ? v : fallback);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

struct Worst {
  double mass_percent = 0.0, height_mm = 0.0, sideways_mm = 0.0;
  int cases = 0, refused = 0;
};

void BM_LayerModelMatrix(benchmark::State& state) {
  const std::string cli = ROLYPOLY_CLI_PATH;
  const fs::path meshes = fs::path(ROLYPOLY_SOURCE_DIR) / "tests" / "data" / "mesh";
  const std::string profiles = std::string(ROLYPOLY_SOURCE_DIR) + "/profiles";
  const fs::path work = bench::cache_dir() / "layer_model_matrix";
  for (auto _ : state) {
    std::vector<std::pair<std::string, Worst>> worst;
    for (const std::string& slicer : words("ROLYPOLY_MATRIX_SLICERS", "prusa-slicer cura-engine")) {
      if (!test::have_program(slicer == "prusa-slicer" ? "prusa-slicer" : "CuraEngine")) continue;
      Worst w;
      for (const std::string& size : words("ROLYPOLY_MATRIX_SIZES", "40 80 120"))
        for (const MeshCase& m : kMeshes) {
          const fs::path dir = work / slicer / (fs::path(m.file).stem().string() + "_" + size);
          fs::remove_all(dir);
          fs::create_directories(dir);
          std::vector<std::string> design = {
              cli,  "design", (meshes / m.file).string(), "--up",       m.up,     "--height",
              size, "-o",     (dir / "toy").string(),     "--profiles", profiles, "-q"};
          if (slicer == "cura-engine")
            design.insert(design.end(), {"--print", "cura_standard_0.2mm", "--density-profile",
                                         "curaengine_gyroid_0.4n_0.2l"});
          const test::CommandResult d = test::run_command(design);
          if (d.exit_code != 0) {
            std::printf("%-12s %-18s %4s mm  refused (exit %d): %s\n", slicer.c_str(), m.file,
                        size.c_str(), d.exit_code, d.err.substr(0, d.err.find('\n')).c_str());
            ++w.refused;
            continue;
          }
          const std::string gcode = (dir / "toy.gcode").string();
          const test::CommandResult s =
              slicer == "prusa-slicer"
                  ? test::run_command({"prusa-slicer", "--export-gcode", "--dont-arrange", "-o",
                                       gcode, (dir / "toy" / "toy.3mf").string()})
                  : test::run_command({cli, "slice", (dir / "toy").string(), "--slicer",
                                       "cura-engine", "-o", gcode, "-q"});
          Result<record::DesignRecord> rec =
              record::read_design_record(dir / "toy" / "design.json");
          Result<std::vector<test::ReferencePartSpec>> parts =
              test::reference_parts_of_design(dir / "toy");
          if (s.exit_code != 0 || !rec || !parts) {
            std::printf("%-12s %-18s %4s mm  not measured: %s\n", slicer.c_str(), m.file,
                        size.c_str(), s.exit_code != 0 ? "the slicer failed" : "design unread");
            ++w.refused;
            continue;
          }
          test::ReferenceOptions o;
          if (slicer == "cura-engine") o.filament_diameter_mm = 1.75;  // rolypoly slice's
          Result<test::ReferenceAnalysis> ref = test::analyse_gcode_reference(gcode, *parts, o);
          if (!ref) {
            std::printf("%-12s %-18s %4s mm  not measured: %s\n", slicer.c_str(), m.file,
                        size.c_str(), ref.error().describe().c_str());
            ++w.refused;
            continue;
          }
          const double mass = rec->result.check.whole.mass_g;
          const Vec3 com = rec->result.check.whole.center_of_mass_mm;
          const double dm = 100.0 * (ref->toy_mass_g - mass) / mass;
          const double dz = ref->toy_com_mm.z() - com.z();
          const double side = (ref->toy_com_mm.head<2>() - com.head<2>()).norm();
          std::printf(
              "%-12s %-18s %4s mm  mass %7.3f g designed, %7.3f g sliced (%+5.2f %%)  height "
              "%+6.3f mm  sideways %5.3f mm\n",
              slicer.c_str(), m.file, size.c_str(), mass, ref->toy_mass_g, dm, dz, side);
          std::fflush(stdout);
          w.mass_percent = std::max(w.mass_percent, std::abs(dm));
          w.height_mm = std::max(w.height_mm, std::abs(dz));
          w.sideways_mm = std::max(w.sideways_mm, side);
          ++w.cases;
        }
      worst.emplace_back(slicer, w);
    }
    for (const auto& [slicer, w] : worst) {
      const std::string k = slicer == "prusa-slicer" ? "prusa_" : "cura_";
      state.counters[k + "cases"] = w.cases;
      state.counters[k + "refused"] = w.refused;
      state.counters[k + "worst_mass_percent"] = w.mass_percent;
      state.counters[k + "worst_height_mm"] = w.height_mm;
      state.counters[k + "worst_sideways_mm"] = w.sideways_mm;
    }
  }
}
BENCHMARK(BM_LayerModelMatrix)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace rolypoly
