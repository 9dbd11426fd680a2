// G-code analysis throughput and peak memory of gcode::measure_gcode (issue 7) on a large
// real file: bunny_576k.stl sliced by prusa-slicer at 150 mm tall (about 84 MB), and the
// same file four times over, whose peak RSS should be the same (the reader streams in
// constant memory). Figures, never pass/fail. Throughput is given per wall-clock second
// and per second of this thread's CPU time: the machine may be shared.
//
// BM_GCodeAgainstWc puts `rolypoly gcode-stats` and `rolypoly verify` (its design loaded and
// the G-code checked) side by side with `wc -l` on the same cached file, in one run (best of
// three each), and prints the ratios of wall-clock times (docs/gcode_attribution.md: at most 4,
// on a quiet machine) and of CPU times (the work, which a shared machine does not change). verify
// needs a design: the bunny's toy (rolypoly design at 130 mm, its toy.3mf sliced by prusa-slicer;
// about 37 MB), made once in the cache (a few minutes). At 150 mm the toy's parts side by side
// no longer fit the MK3S bed (271.7 × 114.1 mm of 250 × 210 mm): the design refuses it.
//
// The G-code is made on the first run (prusa-slicer, about a minute) and cached in
// $ROLYPOLY_BENCH_CACHE, else in bench_cache/ beside the binary.
// Run: build/tests/rolypoly_bench --benchmark_filter=GCode
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>

#include "bench/bench_files.h"
#include "gcode/measure.h"
#include "verify/verify.h"

namespace rolypoly {
namespace {

namespace fs = std::filesystem;

using bench::cache_dir;
using bench::shell_quoted;
const fs::path kBunny = bench::bunny_path();

struct Input {
  std::optional<fs::path> path;
  std::string why_not;  // when there is no path
};

// The bunny stands on its feet (its +Y up), scaled to 150 mm tall, with the project's
// standard print settings (0.2 mm layers, 2 perimeters, gyroid 20 %) and object labels.
Input make_bunny_gcode() {
  const fs::path out = cache_dir() / "bunny_576k_150mm_prusaslicer.gcode";
  if (fs::exists(out)) return {out, ""};
  if (!fs::exists(kBunny)) return {std::nullopt, kBunny.string() + " not found"};
  if (std::system("command -v prusa-slicer >/dev/null 2>&1") != 0)
    return {std::nullopt, "prusa-slicer is not installed: cannot make the G-code"};
  std::error_code ec;
  fs::create_directories(out.parent_path(), ec);
  const fs::path part = out.string() + ".part";
  const fs::path log = out.string() + ".log";
  const std::string command =
      "prusa-slicer --export-gcode --rotate-x 90 --scale-to-fit 1000,1000,150 --center 125,105"
      " --layer-height 0.2 --first-layer-height 0.2 --perimeters 2 --fill-pattern gyroid"
      " --fill-density 20% --gcode-label-objects -o " +
      shell_quoted(part.string()) + " " + shell_quoted(kBunny.string()) + " >" +
      shell_quoted(log.string()) + " 2>&1";
  std::fprintf(stderr, "making %s with prusa-slicer (about a minute)\n", out.c_str());
  if (std::system(command.c_str()) != 0 || !fs::exists(part))
    return {std::nullopt, "prusa-slicer failed, see " + log.string()};
  fs::rename(part, out, ec);  // whole or absent: an interrupted run leaves only .part
  if (ec) return {std::nullopt, "cannot rename " + part.string() + ": " + ec.message()};
  return {out, ""};
}

const Input& bunny_gcode() {
  static const Input input = make_bunny_gcode();
  return input;
}

// The same G-code four times in a row: four times the bytes, the same kind of content.
const Input& bunny_gcode_x4() {
  static const Input input = []() -> Input {
    const Input& one = bunny_gcode();
    if (!one.path) return one;
    const fs::path out = cache_dir() / "bunny_576k_150mm_prusaslicer_x4.gcode";
    if (fs::exists(out) && fs::file_size(out) == 4 * fs::file_size(*one.path)) return {out, ""};
    const fs::path part = out.string() + ".part";
    {
      std::ofstream o(part, std::ios::binary);
      for (int i = 0; i < 4; ++i) {
        std::ifstream in(*one.path, std::ios::binary);
        o << in.rdbuf();
      }
      if (!o) return {std::nullopt, "cannot write " + part.string()};
    }
    std::error_code ec;
    fs::rename(part, out, ec);
    if (ec) return {std::nullopt, "cannot rename " + part.string() + ": " + ec.message()};
    return {out, ""};
  }();
  return input;
}

// A line of /proc/self/status ("VmHWM:  1234 kB") in MB; -1 when absent.
double status_mb(const std::string& key) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind(key, 0) == 0) return std::strtod(line.c_str() + key.size(), nullptr) / 1000.0;
  return -1.0;
}

// Linux ≥ 4.0: writing 5 to clear_refs resets VmHWM to the current RSS, so the peak is
// this benchmark's own. Returns false when the kernel refuses.
bool reset_peak_rss() {
  std::ofstream clear("/proc/self/clear_refs");
  clear << "5";
  clear.flush();
  return static_cast<bool>(clear);
}

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void measure_file(benchmark::State& state, const Input& input) {
  if (!input.path) return state.SkipWithError(input.why_not.c_str());
  const double bytes = static_cast<double>(fs::file_size(*input.path));
  const bool reset = reset_peak_rss();
  const double rss_before_mb = status_mb("VmRSS:");
  double wall_s = 0.0, cpu_s = 0.0;
  std::size_t lines = 0;
  double mass_mm3 = 0.0;
  for (auto _ : state) {
    const auto wall0 = std::chrono::steady_clock::now();
    const double cpu0 = thread_cpu_s();
    Result<gcode::ExtrusionReport> r = gcode::measure_gcode(*input.path);
    cpu_s += thread_cpu_s() - cpu0;
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    if (!r) return state.SkipWithError(r.error().message.c_str());
    lines = r->lines;
    mass_mm3 = r->model_total.volume.zeroth;
  }
  const double n = static_cast<double>(state.iterations());
  state.SetBytesProcessed(static_cast<int64_t>(bytes * n));
  state.counters["file_MB"] = bytes / 1e6;
  state.counters["MB_per_s_wall"] = bytes * n / 1e6 / wall_s;
  state.counters["MB_per_s_cpu"] = bytes * n / 1e6 / cpu_s;
  state.counters["rss_before_MB"] = rss_before_mb;
  // With `reset` 0 the peak is the whole process's so far, not this benchmark's.
  state.counters["peak_rss_MB"] = status_mb("VmHWM:");
  state.counters["peak_reset"] = reset ? 1 : 0;
  state.counters["lines"] = static_cast<double>(lines);
  state.counters["model_mm3"] = mass_mm3;
}

void BM_GCodeMeasureBunny150mm(benchmark::State& state) { measure_file(state, bunny_gcode()); }
BENCHMARK(BM_GCodeMeasureBunny150mm)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

void BM_GCodeMeasureBunny150mmFourTimes(benchmark::State& state) {
  measure_file(state, bunny_gcode_x4());
}
BENCHMARK(BM_GCodeMeasureBunny150mmFourTimes)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

// The bunny's toy: designed at 130 mm (the tallest that fits the MK3S is about 133 mm) and sliced
// from its toy.3mf, cached.
struct ToyInput {
  std::optional<fs::path> gcode, design;
  std::string why_not;
};

const ToyInput& bunny_toy() {
  static const ToyInput input = []() -> ToyInput {
    const fs::path folder = cache_dir() / "bunny_toy_130mm";
    const fs::path gcode = folder / "toy.gcode";
    // A cached toy of an older design.json format is designed again.
    if (fs::exists(gcode) && verify::load_design(folder / "design.json"))
      return {gcode, folder / "design.json", ""};
    if (!fs::exists(kBunny)) return {std::nullopt, std::nullopt, kBunny.string() + " not found"};
    if (std::system("command -v prusa-slicer >/dev/null 2>&1") != 0)
      return {std::nullopt, std::nullopt, "prusa-slicer is not installed"};
    std::error_code stale;
    fs::remove_all(folder, stale);
    const fs::path log = cache_dir() / "bunny_toy.log";
    std::fprintf(stderr, "designing and slicing the bunny's toy into %s (a few minutes)\n",
                 folder.c_str());
    const std::string design = std::string(ROLYPOLY_CLI_PATH) + " design " +
                               shell_quoted(kBunny.string()) + " --up +y --height 130 -o " +
                               shell_quoted(folder.string()) + " --profiles " +
                               shell_quoted(std::string(ROLYPOLY_SOURCE_DIR) + "/profiles") +
                               " -q >" + shell_quoted(log.string()) + " 2>&1";
    if (std::system(design.c_str()) != 0)
      return {std::nullopt, std::nullopt, "rolypoly design failed, see " + log.string()};
    const fs::path part = gcode.string() + ".part";
    const std::string slice =
        "prusa-slicer --export-gcode --dont-arrange -o " + shell_quoted(part.string()) + " " +
        shell_quoted((folder / "toy.3mf").string()) + " >>" + shell_quoted(log.string()) + " 2>&1";
    if (std::system(slice.c_str()) != 0 || !fs::exists(part))
      return {std::nullopt, std::nullopt, "prusa-slicer failed, see " + log.string()};
    std::error_code ec;
    fs::rename(part, gcode, ec);
    if (ec) return {std::nullopt, std::nullopt, ec.message()};
    return {gcode, folder / "design.json", ""};
  }();
  return input;
}

// Wall-clock and CPU seconds of one run: this process's CPU (all its threads) and its
// children's (wc). On a shared machine the wall clock counts the waits for a core too: the CPU
// time is the work, whatever the load.
struct Timing {
  double wall_s = 1e300, cpu_s = 1e300;
};

double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  rusage children{};
  getrusage(RUSAGE_CHILDREN, &children);
  auto seconds = [](const timeval& v) {
    return static_cast<double>(v.tv_sec) + 1e-6 * static_cast<double>(v.tv_usec);
  };
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec) +
         seconds(children.ru_utime) + seconds(children.ru_stime);
}

// Best of three, each figure on its own.
Timing best_of_three(const std::function<void()>& fn) {
  Timing best;
  for (int i = 0; i < 3; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = process_cpu_s();
    fn();
    best.cpu_s = std::min(best.cpu_s, process_cpu_s() - cpu0);
    best.wall_s = std::min(
        best.wall_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

Timing wc_seconds(const fs::path& file) {
  const std::string command = "wc -l " + shell_quoted(file.string()) + " >/dev/null";
  return best_of_three([&] {
    if (std::system(command.c_str()) != 0) std::fprintf(stderr, "wc failed\n");
  });
}

void BM_GCodeAgainstWc(benchmark::State& state) {
  const Input& plain = bunny_gcode();
  const ToyInput& toy = bunny_toy();
  if (!plain.path) return state.SkipWithError(plain.why_not.c_str());
  if (!toy.gcode) return state.SkipWithError(toy.why_not.c_str());
  Result<verify::Design> design = verify::load_design(*toy.design);
  if (!design) return state.SkipWithError(design.error().message.c_str());
  for (auto _ : state) {
    // Warm the page cache for both files first.
    wc_seconds(*plain.path);
    wc_seconds(*toy.gcode);
    const Timing wc_plain = wc_seconds(*plain.path), wc_toy = wc_seconds(*toy.gcode);
    const Timing stats_plain = best_of_three([&] {
      Result<gcode::ExtrusionReport> r = gcode::measure_gcode(*plain.path);
      if (!r) std::fprintf(stderr, "%s\n", r.error().describe().c_str());
    });
    const Timing stats_toy = best_of_three([&] {
      Result<gcode::ExtrusionReport> r = gcode::measure_gcode(*toy.gcode);
      if (!r) std::fprintf(stderr, "%s\n", r.error().describe().c_str());
    });
    // verify as the command runs it: the design loaded, then the G-code checked.
    const Timing verify_toy = best_of_three([&] {
      Result<verify::Design> d = verify::load_design(*toy.design);
      if (!d) return (void)std::fprintf(stderr, "%s\n", d.error().describe().c_str());
      Result<verify::VerifyReport> r =
          verify::verify_print(*toy.gcode, *d, verify::VerifyOptions{});
      if (!r) std::fprintf(stderr, "%s\n", r.error().describe().c_str());
    });
    const Timing load = best_of_three([&] { (void)verify::load_design(*toy.design); });
    state.counters["plain_MB"] = static_cast<double>(fs::file_size(*plain.path)) / 1e6;
    state.counters["toy_MB"] = static_cast<double>(fs::file_size(*toy.gcode)) / 1e6;
    state.counters["wc_plain_s"] = wc_plain.wall_s;
    state.counters["wc_toy_s"] = wc_toy.wall_s;
    state.counters["stats_plain_s"] = stats_plain.wall_s;
    state.counters["stats_toy_s"] = stats_toy.wall_s;
    state.counters["verify_toy_s"] = verify_toy.wall_s;
    state.counters["design_load_s"] = load.wall_s;
    state.counters["stats_over_wc_plain"] = stats_plain.wall_s / wc_plain.wall_s;
    state.counters["stats_over_wc_toy"] = stats_toy.wall_s / wc_toy.wall_s;
    state.counters["verify_over_wc_toy"] = verify_toy.wall_s / wc_toy.wall_s;
    state.counters["stats_cpu_over_wc_cpu_plain"] = stats_plain.cpu_s / wc_plain.cpu_s;
    state.counters["verify_cpu_over_wc_cpu_toy"] = verify_toy.cpu_s / wc_toy.cpu_s;
    std::printf(
        "wall clock: gcode-stats / wc -l: %.2f (84 MB bunny: %.3f s / %.3f s), %.2f (bunny toy: "
        "%.3f s / %.3f s); verify / wc -l: %.2f (bunny toy: %.3f s, of which design load %.3f s "
        "/ %.3f s)\n"
        "CPU time:   gcode-stats / wc -l: %.2f (84 MB bunny: %.3f s / %.3f s); verify / wc -l: "
        "%.2f (bunny toy: %.3f s / %.3f s)\n",
        stats_plain.wall_s / wc_plain.wall_s, stats_plain.wall_s, wc_plain.wall_s,
        stats_toy.wall_s / wc_toy.wall_s, stats_toy.wall_s, wc_toy.wall_s,
        verify_toy.wall_s / wc_toy.wall_s, verify_toy.wall_s, load.wall_s, wc_toy.wall_s,
        stats_plain.cpu_s / wc_plain.cpu_s, stats_plain.cpu_s, wc_plain.cpu_s,
        verify_toy.cpu_s / wc_toy.cpu_s, verify_toy.cpu_s, wc_toy.cpu_s);
  }
}
BENCHMARK(BM_GCodeAgainstWc)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace rolypoly
