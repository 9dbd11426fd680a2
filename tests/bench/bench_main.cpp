// The one main() of rolypoly_bench (tests/CMakeLists.txt links benchmark::benchmark, not
// benchmark_main): every other tests/bench/*.cpp only registers benchmarks.
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
