// The full check of the toy (docs/design.md, "Checks of the whole toy") on a toy designed from
// bunny_576k.stl: tilt curves at 1° over 360 azimuths, 10 s of rocking, 1000 tolerance samples
// (figures, never pass/fail). Run: build/tests/rolypoly_bench --benchmark_filter=Analysis
#include <benchmark/benchmark.h>

#include <filesystem>

#include "analysis/toy_analysis.h"
#include "design/design_toy.h"
#include "design/orientation.h"
#include "mesh/mesh_reader.h"
#include "mesh/validate.h"

namespace rolypoly {
namespace {

const std::filesystem::path kBunny =
    std::filesystem::path(ROLYPOLY_SHARED_MESHES_DIR) / "bunny_576k.stl";

design::DesignSettings settings() {
  design::DesignSettings s;
  s.material.id = "pla";
  s.material.name = "PLA";
  s.material.density_g_cm3 = 1.24;
  s.printer = {"prusa_mk3s", "MK3S", 250, 210, 210, 0.4};
  s.density.points = {{0, 0.0}, {100, 1.0}};
  return s;
}

const design::Design* bunny_design() {
  static const std::optional<design::Design> d = []() -> std::optional<design::Design> {
    Result<mesh::TriangleMesh> soup = mesh::read_mesh(kBunny);
    if (!soup) return std::nullopt;
    mesh::ValidatedMesh v = mesh::validate_and_repair(std::move(*soup));
    design::OrientOptions o;
    o.up = design::UpAxis::kPosY;
    o.height_mm = 80.0;
    Result<design::OrientedMesh> oriented = design::orient_and_scale(std::move(v.mesh), o);
    if (!oriented) return std::nullopt;
    Result<design::PreparedUpper> u = design::prepare_upper(oriented->mesh, {});
    if (!u) return std::nullopt;
    Result<design::Design> d = design::design_toy(*u, settings());
    if (!d) return std::nullopt;
    return std::move(*d);
  }();
  return d ? &*d : nullptr;
}

void BM_AnalysisBunnyFullCheck(benchmark::State& state) {
  const design::Design* d = bunny_design();
  if (!d) {
    state.SkipWithError("bunny_576k.stl not found or not designable (../shared/meshes)");
    return;
  }
  analysis::ToyAnalysis a;
  for (auto _ : state) {
    a = analysis::analyse_toy(*d, settings(), {});
    benchmark::DoNotOptimize(a);
  }
  state.counters["hull_vertices"] = static_cast<double>(a.hull_vertices);
  state.counters["mesh_vertices"] =
      static_cast<double>(d->upper_toy.vertices.size() + d->base_toy.vertices.size());
  state.counters["azimuths"] = static_cast<double>(a.tilt.curves.size());
  state.counters["samples"] = a.tolerance.samples;
  state.counters["righting_deg"] = a.tilt.min_righting_tilt_deg;
  state.counters["p_rights"] = a.tolerance.all.probability;
}
BENCHMARK(BM_AnalysisBunnyFullCheck)->Unit(benchmark::kMillisecond)->Iterations(3);

// The parts on their own, on the same toy.
void BM_AnalysisBunnyHull(benchmark::State& state) {
  const design::Design* d = bunny_design();
  if (!d) return state.SkipWithError("bunny_576k.stl not found");
  const analysis::ToyModel m = analysis::toy_model(*d);
  for (auto _ : state) benchmark::DoNotOptimize(analysis::convex_hull(m.points));
}
BENCHMARK(BM_AnalysisBunnyHull)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_AnalysisBunnyTiltCurves(benchmark::State& state) {
  const design::Design* d = bunny_design();
  if (!d) return state.SkipWithError("bunny_576k.stl not found");
  const analysis::ToyModel m = analysis::toy_model(*d);
  const analysis::ConvexHull hull = analysis::convex_hull(m.points);
  for (auto _ : state) benchmark::DoNotOptimize(analysis::analyse_tilt(m, hull));
}
BENCHMARK(BM_AnalysisBunnyTiltCurves)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_AnalysisBunnyRocking(benchmark::State& state) {
  const design::Design* d = bunny_design();
  if (!d) return state.SkipWithError("bunny_576k.stl not found");
  const analysis::ToyModel m = analysis::toy_model(*d);
  const analysis::ConvexHull hull = analysis::convex_hull(m.points);
  for (auto _ : state) benchmark::DoNotOptimize(analysis::simulate_rocking(m, hull));
}
BENCHMARK(BM_AnalysisBunnyRocking)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_AnalysisBunnyTolerance(benchmark::State& state) {
  const design::Design* d = bunny_design();
  if (!d) return state.SkipWithError("bunny_576k.stl not found");
  const analysis::ToleranceModel m = analysis::tolerance_model(*d);
  for (auto _ : state) benchmark::DoNotOptimize(analysis::analyse_tolerance(m));
}
BENCHMARK(BM_AnalysisBunnyTolerance)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace rolypoly
