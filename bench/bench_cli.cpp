// What `ntrailer simulate e4 -o DIR` spends its time on, phase by phase, in the library calls the
// command makes: loading the built-in scenario, running it (closed loop + log + summary), and
// writing trajectory.csv and summary.json. Process start-up is measured apart (README).
#include "bench_common.hpp"

#include <ntrailer/io/output.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <unistd.h>
#include <filesystem>
#include <string>

namespace ntrailer::bench {
namespace {

void cli_load(benchmark::State& state) {
  for (auto _ : state) {
    Scenario sc = load_scenario("e4");
    benchmark::DoNotOptimize(sc.trailers.data());
  }
}

void cli_run(benchmark::State& state) {
  const Scenario sc = load_scenario("e4");
  for (auto _ : state) {
    RunResult r = run_scenario(sc);
    benchmark::DoNotOptimize(r.trajectory.values.data());
  }
}

void cli_format_csv(benchmark::State& state) {
  const Scenario sc = load_scenario("e4");
  const RunResult r = run_scenario(sc);
  for (auto _ : state) {
    const std::string text = trajectory_csv(r.trajectory);
    benchmark::DoNotOptimize(text.data());
  }
}

void cli_write(benchmark::State& state) {
  const Scenario sc = load_scenario("e4");
  const RunResult r = run_scenario(sc);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ntrailer-bench-" + std::to_string(getpid()));
  for (auto _ : state) write_run(dir.string(), sc, r, true);
  std::filesystem::remove_all(dir);
}

[[maybe_unused]] const bool registered = [] {
  benchmark::RegisterBenchmark("cli_e4/load", cli_load)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("cli_e4/run", cli_run)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("cli_e4/format_csv", cli_format_csv)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("cli_e4/write", cli_write)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  return true;
}();

}  // namespace
}  // namespace ntrailer::bench
