// A parameter sweep: E2A parkings (40 s) from a grid of 16 initial postures, each a whole
// run_scenario (closed loop, log and summary), shared out to 1 or 2 worker threads through an
// atomic index. Reported as runs per wall second; the speed-up is the 2-thread rate over the
// 1-thread rate. Next to it the same 16 closed loops alone (controller, plant, reference; no log,
// no summary): the sweep's CPU per run over that is the per-run overhead of a sweep.
#include "bench_common.hpp"

#include <ntrailer/core/simulation.hpp>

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

// The closed loop of each grid scenario alone, as simulate_closed_loop runs it in double with N
// at run time (what run_scenario runs, without its recorder, its summary and its set-up).
void sweep_closed_loops(benchmark::State& state) {
  static const std::vector<Scenario> grid = sweep_grid();
  double final_x = 0;
  for (auto _ : state) {
    for (const Scenario& sc : grid) {
      CascadedVfoController<double> controller(sc.controller_model(), sc.controller);
      ReferenceSampler<double> reference(std::get<SetPoint<double>>(sc.reference),
                                         sc.controller.vfo.sigma);
      const SimulationParams<double> sim{sc.simulation.duration, sc.simulation.control_period,
                                         sc.simulation.substeps};
      StateVector<double, kDynamic> q = sc.initial_state();
      simulate_closed_loop(sc.vehicle(), controller, reference, sim, q,
                           [](const SimulationSample<double, kDynamic>&) {});
      final_x += q[sc.trailer_count() + 1];
    }
  }
  benchmark::DoNotOptimize(final_x);
  state.counters["runs"] = double(grid.size());
}

[[maybe_unused]] const bool registered = [] {
  benchmark::RegisterBenchmark("sweep/e2a_x16/closed_loops", sweep_closed_loops)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("sweep/e2a_x16/threads", sweep)
      ->Arg(1)
      ->Arg(2)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace
}  // namespace ntrailer::bench
