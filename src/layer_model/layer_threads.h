#pragma once
// Independent work on a part's layers spread over the machine's cores: [0, n) cut into one
// run of consecutive items per thread, the first run on the caller's thread. Each run writes
// only its own items' results, so the results are those of one thread doing all of them.

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace rolypoly::layer_model {

// Threads for n items, each thread given at least `min_items` of them: a thread costs more
// than a few items of work.
inline std::size_t threads_for(std::size_t n, std::size_t min_items) {
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  return std::clamp<std::size_t>(n / std::max<std::size_t>(min_items, 1), 1, cores);
}

// The start of each of `threads` runs of [0, n), and n: bounds[t] to bounds[t + 1] is run t.
inline std::vector<std::size_t> run_bounds(std::size_t n, std::size_t threads) {
  std::vector<std::size_t> bounds;
  for (std::size_t t = 0; t <= threads; ++t) bounds.push_back(n * t / threads);
  return bounds;
}

// run(t, begin, end) for each run; returns once every run is done. `run` must not throw.
template <typename Run>
void in_runs(const std::vector<std::size_t>& bounds, Run run) {
  std::vector<std::thread> others;
  for (std::size_t t = 1; t + 1 < bounds.size(); ++t)
    others.emplace_back([&run, &bounds, t] { run(t, bounds[t], bounds[t + 1]); });
  if (bounds.size() > 1) run(std::size_t{0}, bounds[0], bounds[1]);
  for (std::thread& other : others) other.join();
}

// each(i) for every i in [first, n), in runs of at least `min_items` on the cores. `each`
// must not throw.
template <typename Each>
void for_each_layer(std::size_t first, std::size_t n, std::size_t min_items, Each each) {
  if (first >= n) return;
  const std::vector<std::size_t> bounds = run_bounds(n - first, threads_for(n - first, min_items));
  in_runs(bounds, [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = first + begin; i < first + end; ++i) each(i);
  });
}

}  // namespace rolypoly::layer_model
