// The whole `rolypoly design` of the large shared mesh against the slicer (issue 12, item 4):
// `rolypoly design bunny_576k.stl --up +y --height 100 -o <folder>`, outputs and analysis
// included, and `prusa-slicer --export-gcode` of the same mesh stood on its feet and scaled to
// 100 mm tall, one after the other in the same run. Each is a child process measured on its own
// (wait4): wall-clock and CPU seconds (user + system), and the design's peak resident memory
// (ru_maxrss) against the input file's size. The target: design at most a quarter of the
// slicer's time, peak memory under 10 × the file. Figures, never pass/fail; on a shared machine
// the CPU times are the work, the wall clock counts the waits for a core too.
//
// Outputs go to $ROLYPOLY_BENCH_CACHE/design_vs_slicer/ (else bench_cache/ beside the binary),
// remade on every run. Skips when the mesh or prusa-slicer is absent.
// Run: build/tests/rolypoly_bench --benchmark_filter=DesignAgainstPrusaSlicer
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "bench/bench_files.h"

extern char** environ;

namespace rolypoly {
namespace {

namespace fs = std::filesystem;

struct ChildRun {
  bool ok = false;
  std::string why_not;  // when not ok
  double wall_s = 0.0, user_s = 0.0, system_s = 0.0;
  double peak_rss_mb = 0.0;  // ru_maxrss: the child's own peak
  double cpu_s() const { return user_s + system_s; }
};

double seconds(const timeval& v) {
  return static_cast<double>(v.tv_sec) + 1e-6 * static_cast<double>(v.tv_usec);
}

// Runs argv (looked up on PATH) with stdout and stderr into `log`, and measures it alone.
ChildRun run_child(const std::vector<std::string>& argv, const fs::path& log) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  ChildRun run;
  pid_t pid = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    run.why_not = "cannot run " + argv[0];
    return run;
  }
  int status = 0;
  rusage usage{};
  if (wait4(pid, &status, 0, &usage) != pid) {
    run.why_not = "lost " + argv[0];
    return run;
  }
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.user_s = seconds(usage.ru_utime);
  run.system_s = seconds(usage.ru_stime);
  run.peak_rss_mb = static_cast<double>(usage.ru_maxrss) / 1000.0;  // kB on Linux
  run.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (!run.ok) run.why_not = argv[0] + " failed, see " + log.string();
  return run;
}

void BM_DesignAgainstPrusaSlicer(benchmark::State& state) {
  const fs::path mesh = bench::bunny_path();
  if (!fs::exists(mesh)) return state.SkipWithError((mesh.string() + " not found").c_str());
  if (std::system("command -v prusa-slicer >/dev/null 2>&1") != 0)
    return state.SkipWithError("prusa-slicer is not installed");
  const fs::path work = bench::cache_dir() / "design_vs_slicer";
  std::error_code ec;
  fs::remove_all(work, ec);
  fs::create_directories(work, ec);
  if (ec) return state.SkipWithError(("cannot create " + work.string()).c_str());
  const double file_mb = static_cast<double>(fs::file_size(mesh)) / 1e6;
  const std::vector<std::string> design = {ROLYPOLY_CLI_PATH,
                                           "design",
                                           mesh.string(),
                                           "--up",
                                           "+y",
                                           "--height",
                                           "100",
                                           "-o",
                                           (work / "design").string(),
                                           "--profiles",
                                           std::string(ROLYPOLY_SOURCE_DIR) + "/profiles",
                                           "-q"};
  // Stood on its feet (+Y up) and 100 mm tall, with the project's standard print settings
  // (0.2 mm layers, 2 perimeters, gyroid 20 %), as gcode_bench.cpp slices it.
  const std::vector<std::string> slice = {"prusa-slicer",
                                          "--export-gcode",
                                          "--rotate-x",
                                          "90",
                                          "--scale-to-fit",
                                          "1000,1000,100",
                                          "--center",
                                          "125,105",
                                          "--layer-height",
                                          "0.2",
                                          "--first-layer-height",
                                          "0.2",
                                          "--perimeters",
                                          "2",
                                          "--fill-pattern",
                                          "gyroid",
                                          "--fill-density",
                                          "20%",
                                          "-o",
                                          (work / "bunny_100mm.gcode").string(),
                                          mesh.string()};
  for (auto _ : state) {
    const ChildRun d = run_child(design, work / "design.log");
    if (!d.ok) return state.SkipWithError(d.why_not.c_str());
    const ChildRun p = run_child(slice, work / "prusa-slicer.log");
    if (!p.ok) return state.SkipWithError(p.why_not.c_str());
    state.counters["design_wall_s"] = d.wall_s;
    state.counters["design_cpu_s"] = d.cpu_s();
    state.counters["design_system_s"] = d.system_s;
    state.counters["slicer_wall_s"] = p.wall_s;
    state.counters["slicer_cpu_s"] = p.cpu_s();
    state.counters["design_over_slicer_wall"] = d.wall_s / p.wall_s;
    state.counters["design_over_slicer_cpu"] = d.cpu_s() / p.cpu_s();
    state.counters["file_MB"] = file_mb;
    state.counters["design_peak_rss_MB"] = d.peak_rss_mb;
    state.counters["design_rss_over_file"] = d.peak_rss_mb / file_mb;
    std::printf(
        "rolypoly design: %.2f s wall, %.2f s CPU (%.2f s user, %.2f s system), peak RSS %.0f MB "
        "= %.1f x the %.1f MB file (target < 10 x)\n"
        "prusa-slicer:    %.2f s wall, %.2f s CPU (%.2f s user, %.2f s system), peak RSS %.0f "
        "MB\n"
        "design / slicer: %.3f wall clock, %.3f CPU time (target <= 0.25)\n",
        d.wall_s, d.cpu_s(), d.user_s, d.system_s, d.peak_rss_mb, d.peak_rss_mb / file_mb, file_mb,
        p.wall_s, p.cpu_s(), p.user_s, p.system_s, p.peak_rss_mb, d.wall_s / p.wall_s,
        d.cpu_s() / p.cpu_s());
  }
}
BENCHMARK(BM_DesignAgainstPrusaSlicer)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace rolypoly
