// ntrailer_bench: runs every suite (5 repetitions by default; each figure is the median of the
// repetitions, CPU time for one thread, wall time for the sweep) and closes with the ratios the
// performance targets are stated in. Any Google Benchmark flag can be added and overrides these
// defaults, e.g. --benchmark_filter=step/double or --benchmark_repetitions=9. With --targets it
// runs only what the targets need and prints only the targets, each with its ratio and verdict.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <map>
#include <string>
#include <vector>

namespace {

struct Figure {
  double cpu_ns{0};
  double real_ns{0};
};

double to_ns(benchmark::TimeUnit unit) {
  switch (unit) {
    case benchmark::kNanosecond:
      return 1;
    case benchmark::kMicrosecond:
      return 1e3;
    case benchmark::kMillisecond:
      return 1e6;
    case benchmark::kSecond:
      return 1e9;
  }
  return 1;
}

// The console output as usual, plus the median of every benchmark kept by name.
class MedianCollector : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      const bool single = r.run_type == Run::RT_Iteration && r.repetitions <= 1;
      if (r.error_occurred || !(median || single)) continue;
      std::string name = r.run_name.function_name;
      if (!r.run_name.args.empty()) name += "/" + r.run_name.args;
      const double unit = to_ns(r.time_unit);
      figures[name] = {r.GetAdjustedCPUTime() * unit, r.GetAdjustedRealTime() * unit};
    }
  }
  std::map<std::string, Figure> figures;
};

class Summary {
 public:
  explicit Summary(const std::map<std::string, Figure>& f) : f_(f) {}

  bool has(const std::string& n) const { return f_.count(n) != 0; }
  double cpu(const std::string& n) const { return f_.at(n).cpu_ns; }
  double real(const std::string& n) const { return f_.at(n).real_ns; }

  void print(bool targets_only) const {
    std::printf("\nntrailer_bench summary (medians; CPU time, wall time for the sweep)\n");
    if (!targets_only) step_table();
    targets();
  }

 private:
  void step_table() const {
    static const int ns[] = {1, 2, 3, 5, 10, 20, 50, 100};
    for (const char* scalar : {"double", "float"}) {
      const std::string s = scalar;
      if (!has("floor/" + s + "/N:3")) continue;
      std::printf(
          "\n%-6s     N   step fixed [ns]  step dyn [ns]  floor [ns]  fixed/floor  dyn/floor"
          "  fixed/N [ns]\n",
          scalar);
      for (const int n : ns) {
        const std::string k = "/N:" + std::to_string(n);
        if (!has("floor/" + s + k) || !has("step/" + s + "/fixed" + k) ||
            !has("step/" + s + "/dynamic" + k))
          continue;
        const double fx = cpu("step/" + s + "/fixed" + k), dy = cpu("step/" + s + "/dynamic" + k),
                     fl = cpu("floor/" + s + k);
        std::printf("%-6s %5d   %15.1f  %13.1f  %10.1f  %11.2f  %9.2f  %12.1f\n", "", n, fx, dy, fl,
                    fx / fl, dy / fl, fx / n);
      }
    }
  }

  static const char* verdict(bool ok) { return ok ? "met" : "MISSED"; }

  // One line per target: what, the measured ratio, the bound, the verdict and the figures.
  void line(const std::string& what, double ratio, const char* cmp, double bound,
            const std::string& detail) const {
    const bool ok = cmp[0] == '<' ? ratio <= bound : ratio >= bound;
    std::printf("%-52s %6.2f x  %s %4.2f  %-6s  %s\n", what.c_str(), ratio, cmp, bound, verdict(ok),
                detail.c_str());
  }

  static std::string ns(double a, double b, const char* unit, double scale) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%.1f vs %.1f %s)", a * scale, b * scale, unit);
    return buf;
  }

  void targets() const {
    std::printf("\n%-52s %8s  %7s  %-6s\n", "target", "measured", "bound", "verdict");
    for (const char* scalar : {"double", "float"})
      for (const char* kind : {"fixed", "dynamic"}) {
        const std::string s = scalar;
        const std::string step = "step/" + s + "/" + kind + "/N:3", floor = "floor/" + s + "/N:3";
        if (has(step) && has(floor))
          line("step / trig floor, N = 3, " + s + ", N " + kind, cpu(step) / cpu(floor), "<=", 1.4,
               ns(cpu(step), cpu(floor), "ns", 1));
      }
    // Per-trailer cost as the marginal cost of one more trailer around N: (t(5) - t(1)) / 4 at
    // N = 3, (t(100) - t(50)) / 50 at N = 100.
    for (const char* kind : {"fixed", "dynamic"}) {
      const std::string p = std::string("step/double/") + kind + "/N:";
      if (has(p + "1") && has(p + "5") && has(p + "50") && has(p + "100")) {
        const double c3 = (cpu(p + "5") - cpu(p + "1")) / 4;
        const double c100 = (cpu(p + "100") - cpu(p + "50")) / 50;
        line(std::string("per-trailer cost N = 100 / N = 3, double, ") + kind, c100 / c3, "<=", 1.2,
             ns(c100, c3, "ns per trailer", 1));
      }
    }
    if (has("rk4/double/fixed/N:3") && has("rk4_floor/double/N:3"))
      std::printf("%-52s %6.2f x  (not a target) %s\n", "rk4 step / its floor, N = 3, double",
                  cpu("rk4/double/fixed/N:3") / cpu("rk4_floor/double/N:3"),
                  ns(cpu("rk4/double/fixed/N:3"), cpu("rk4_floor/double/N:3"), "ns", 1).c_str());
    constexpr double kE4Periods = 7000;
    for (const char* kind : {"fixed", "dynamic"}) {
      const std::string cl = std::string("closed_loop_e4/double/") + kind;
      if (has(cl) && has("closed_loop_floor/double/period")) {
        const double floor = kE4Periods * cpu("closed_loop_floor/double/period");
        line(std::string("closed loop E4 / its floor, double, N ") + kind, cpu(cl) / floor,
             "<=", 1.25, ns(cpu(cl), floor, "ms", 1e-6));
      }
    }
    const std::string plain = "step/double/fixed/N:3", guarded = "guard/step/double/fixed/N:3";
    if (has(plain) && has(guarded))
      line("guarded step / plain step, N = 3, limits far", cpu(guarded) / cpu(plain), "<=", 1.4,
           ns(cpu(guarded), cpu(plain), "ns", 1));
    if (has("cli_e4/process") && has("cli_e4/run"))
      // cli_e4/process reports the child's CPU time (user + system) as its manual time.
      line("simulate e4: whole process / run_scenario, CPU",
           real("cli_e4/process") / cpu("cli_e4/run"), "<=", 1.5,
           ns(real("cli_e4/process"), cpu("cli_e4/run"), "ms", 1e-6));
    if (has("cli_e4/process") && has("cli/startup") && has("cli_e4/load") && has("cli_e4/run") &&
        has("cli_e4/write")) {
      // Where the process's CPU goes: its phases measured apart (start-up as a process of its
      // own, the library calls in this one); what is left is what they do not see (first-touch
      // page faults of the trajectory's memory, exit).
      const double all = real("cli_e4/process"), start = real("cli/startup"),
                   load = cpu("cli_e4/load"), run = cpu("cli_e4/run"), write = cpu("cli_e4/write");
      std::printf(
          "%-52s %6s    (not a target) start-up %.1f, load %.1f, run %.1f, write_run %.1f, "
          "rest %.1f ms\n",
          "simulate e4: where the process's CPU goes", "", start * 1e-6, load * 1e-6, run * 1e-6,
          write * 1e-6, (all - start - load - run - write) * 1e-6);
    }
    const std::string s1 = "sweep/e2a_x16/threads/1", s2 = "sweep/e2a_x16/threads/2",
                      loops = "sweep/e2a_x16/closed_loops";
    if (has(s1) && has(loops)) {
      // The 1-thread sweep runs all 16 runs on the measuring thread: its CPU per run less the
      // closed loop's is what a run adds (instantiation, recorder, summary).
      const double per_run = cpu(s1) / 16, loop = cpu(loops) / 16;
      line("sweep per-run overhead / closed loop (1 thread)", (per_run - loop) / loop, "<=", 0.1,
           ns(per_run - loop, loop, "ms", 1e-6));
    }
    if (has(s1) && has(s2)) {
      line("sweep speed-up, 2 threads over 1 (wall)", real(s1) / real(s2), ">=", 1.8,
           ns(16 / (real(s2) * 1e-9), 16 / (real(s1) * 1e-9), "runs per s", 1));
      // CPU time is the calling thread's: on 2 threads it ran half the runs. A ratio near 1 means
      // the runs cost the same in parallel, so 2 free cores would give a speed-up near 2.
      std::printf("%-52s %6.2f x  (not a target) %s\n", "sweep CPU per run, 2 threads / 1 thread",
                  2 * cpu(s2) / cpu(s1), ns(2 * cpu(s2) / 16, cpu(s1) / 16, "ms", 1e-6).c_str());
    }
    std::printf(
        "(the firmware's step / floor on the Cortex-M4F is the firmware test's figure: "
        "ctest -R firmware -V)\n");
  }

  const std::map<std::string, Figure>& f_;
};

}  // namespace

// --targets: only the benchmarks the targets are computed from, then only the targets table.
constexpr char kTargetsFilter[] =
    "--benchmark_filter=^(step/(double|float)/(fixed|dynamic)/N:(1|3|5|50|100)|"
    "floor/(double|float)/N:3|guard/step/double/fixed/N:3|closed_loop_e4/double/.*|"
    "closed_loop_floor/double/period|cli_e4/(load|run|process/manual_time|write/real_time)|"
    "cli/startup/manual_time|sweep/e2a_x16/.*)$";

int main(int argc, char** argv) {
  // Defaults first, so that the caller's own flags (parsed later) win.
  std::vector<char*> args{argv[0]};
  bool targets_only = false;
  static char filter[sizeof kTargetsFilter];
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--targets") targets_only = true;
  if (targets_only) {
    std::copy(std::begin(kTargetsFilter), std::end(kTargetsFilter), filter);
    args.push_back(filter);
  }
  static char reps[] = "--benchmark_repetitions=5";
  static char aggregates[] = "--benchmark_report_aggregates_only=true";
  static char min_time[] = "--benchmark_min_time=0.1";
  args.push_back(reps);
  args.push_back(aggregates);
  args.push_back(min_time);
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) != "--targets") args.push_back(argv[i]);
  int n = int(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  MedianCollector reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  Summary(reporter.figures).print(targets_only);
  benchmark::Shutdown();
  return 0;
}
