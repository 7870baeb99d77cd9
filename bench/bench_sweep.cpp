// A parameter sweep: E2A parkings (40 s) from a grid of 16 initial postures, each a whole
// run_scenario (closed loop, log and summary), shared out to 1 or 2 worker threads through an
// atomic index. Reported as runs per wall second; the speed-up is the 2-thread rate over the
// 1-thread rate.
#include "bench_common.hpp"

#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <atomic>
#include <thread>
#include <vector>

namespace ntrailer::bench {
namespace {

std::vector<Scenario> sweep_grid() {
  const Scenario base = load_scenario("e2a");
  std::vector<Scenario> grid;
  for (const double theta : {0.3, 0.5, 0.7, 0.9})
    for (const double y : {0.3, 0.4, 0.5, 0.6}) {
      Scenario s = base;
      s.initial_posture.theta = theta;
      s.initial_posture.y = y;
      grid.push_back(s);
    }
  return grid;
}

/// Runs every scenario of `grid` on `threads` threads; returns how many converged.
int run_sweep(const std::vector<Scenario>& grid, int threads) {
  std::atomic<std::size_t> next{0};
  std::atomic<int> converged{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < grid.size(); i = next++)
      if (run_scenario(grid[i]).summary.converged) ++converged;
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  return converged.load();
}

void sweep(benchmark::State& state) {
  static const std::vector<Scenario> grid = sweep_grid();
  const int threads = int(state.range(0));
  int converged = 0;
  for (auto _ : state) converged = run_sweep(grid, threads);
  state.counters["runs"] = double(grid.size());
  state.counters["converged"] = double(converged);
  state.counters["runs_per_s"] =
      benchmark::Counter(double(grid.size()), benchmark::Counter::kIsIterationInvariantRate);
}

[[maybe_unused]] const bool registered = [] {
  benchmark::RegisterBenchmark("sweep/e2a_x16/threads", sweep)
      ->Arg(1)
      ->Arg(2)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace
}  // namespace ntrailer::bench
