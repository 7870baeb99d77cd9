// What `ntrailer simulate e4 -o DIR` spends its time on, phase by phase, in the library calls the
// command makes: loading the built-in scenario, running it (closed loop + log + summary), and
// writing the run directory; the whole process, `ntrailer simulate e4 -o DIR -f -q` started as a
// child, and the start-up alone (`ntrailer --version`), their CPU time (user + system, from
// wait4) as the figure. DIR is under $TMPDIR (else /tmp).
#include "bench_common.hpp"

#include <ntrailer/io/output.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

extern char** environ;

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

// CPU seconds (user + system) of one `ntrailer ARGS...` started as a child with its output
// discarded; < 0 if it failed.
double process_cpu(std::vector<std::string> args) {
  args.insert(args.begin(), NTRAILER_CLI_PATH);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t quiet;
  posix_spawn_file_actions_init(&quiet);
  posix_spawn_file_actions_addopen(&quiet, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[0], &quiet, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&quiet);
  if (spawned != 0) return -1;
  int status = 0;
  rusage use{};
  if (wait4(pid, &status, 0, &use) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return -1;
  const auto seconds = [](const timeval& t) { return double(t.tv_sec) + 1e-6 * double(t.tv_usec); };
  return seconds(use.ru_utime) + seconds(use.ru_stime);
}

void cli_process(benchmark::State& state) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ntrailer-bench-p" + std::to_string(getpid()));
  for (auto _ : state) {
    const double cpu = process_cpu({"simulate", "e4", "-o", dir.string(), "-f", "-q"});
    if (cpu < 0) {
      state.SkipWithError("ntrailer simulate e4 failed");
      break;
    }
    state.SetIterationTime(cpu);
  }
  std::filesystem::remove_all(dir);
}

// What any `ntrailer` process pays before and after its command: exec, the dynamic loader,
// static initialisers, the command-line parser, exit. `ntrailer --version` does nothing else.
void cli_startup(benchmark::State& state) {
  for (auto _ : state) {
    const double cpu = process_cpu({"--version"});
    if (cpu < 0) {
      state.SkipWithError("ntrailer --version failed");
      break;
    }
    state.SetIterationTime(cpu);
  }
}

[[maybe_unused]] const bool registered = [] {
  // Manual time: the child's CPU time, reported as this benchmark's real time.
  benchmark::RegisterBenchmark("cli_e4/process", cli_process)
      ->Unit(benchmark::kMillisecond)
      ->UseManualTime();
  benchmark::RegisterBenchmark("cli/startup", cli_startup)
      ->Unit(benchmark::kMillisecond)
      ->UseManualTime();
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
