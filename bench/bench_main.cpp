// ntrailer_bench: runs every suite (5 repetitions by default; each figure is the median of the
// repetitions, CPU time for one thread, wall time for the sweep) and closes with the ratios the
// performance targets are stated in. Any Google Benchmark flag can be added and overrides these
// defaults, e.g. --benchmark_filter=step/double or --benchmark_repetitions=9.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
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

  void print() const {
    std::printf("\nntrailer_bench summary (medians; CPU time, wall time for the sweep)\n");
    step_table();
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

  void targets() const {
    std::printf("\ntarget                                             measured   target   \n");
    for (const char* kind : {"fixed", "dynamic"}) {
      const std::string step = std::string("step/double/") + kind + "/N:3";
      if (has(step) && has("floor/double/N:3")) {
        const double r = cpu(step) / cpu("floor/double/N:3");
        std::printf("step / trig floor, N = 3, double, N %-8s       %6.2f x   <= 1.50  %s\n", kind,
                    r, verdict(r <= 1.5));
      }
    }
    // Per-trailer cost as the marginal cost of one more trailer around N: (t(5) - t(1)) / 4 at
    // N = 3, (t(100) - t(50)) / 50 at N = 100.
    for (const char* kind : {"fixed", "dynamic"}) {
      const std::string p = std::string("step/double/") + kind + "/N:";
      if (has(p + "1") && has(p + "5") && has(p + "50") && has(p + "100")) {
        const double c3 = (cpu(p + "5") - cpu(p + "1")) / 4;
        const double c100 = (cpu(p + "100") - cpu(p + "50")) / 50;
        std::printf(
            "per-trailer cost N = 100 / N = 3, double, %-7s  %6.2f x   <= 1.20  %s"
            "   (%.1f vs %.1f ns per trailer)\n",
            kind, c100 / c3, verdict(c100 / c3 <= 1.2), c100, c3);
      }
    }
    if (has("rk4/double/fixed/N:3") && has("rk4_floor/double/N:3"))
      std::printf(
          "rk4 step / its floor, N = 3, double               %6.2f x   (%.1f ns vs %.1f ns)\n",
          cpu("rk4/double/fixed/N:3") / cpu("rk4_floor/double/N:3"), cpu("rk4/double/fixed/N:3"),
          cpu("rk4_floor/double/N:3"));
    constexpr double kE4Duration = 70, kE4Periods = 7000;
    for (const char* kind : {"fixed", "dynamic"}) {
      const std::string cl = std::string("closed_loop_e4/double/") + kind;
      if (has(cl) && has("closed_loop_floor/double/period")) {
        const double floor = kE4Periods * cpu("closed_loop_floor/double/period");
        const double r = cpu(cl) / floor;
        std::printf(
            "closed loop E4 / its floor, double, N %-8s     %6.2f x   <= 1.50  %s"
            "   (%.0f vs floor %.0f simulated s per s)\n",
            kind, r, verdict(r <= 1.5), kE4Duration / (cpu(cl) * 1e-9),
            kE4Duration / (floor * 1e-9));
      }
    }
    const std::string s1 = "sweep/e2a_x16/threads/1", s2 = "sweep/e2a_x16/threads/2";
    if (has(s1) && has(s2)) {
      const double r = real(s1) / real(s2);
      std::printf(
          "sweep speed-up, 2 threads over 1 (wall)            %6.2f x   >= 1.80  %s"
          "   (%.0f vs %.0f runs per s)\n",
          r, verdict(r >= 1.8), 16 / (real(s2) * 1e-9), 16 / (real(s1) * 1e-9));
      // CPU time is the calling thread's: on 2 threads it ran half the runs. A ratio near 1 means
      // the runs cost the same in parallel, so 2 free cores would give a speed-up near 2.
      std::printf(
          "sweep CPU per run, 2 threads / 1 thread            %6.2f x   (%.1f vs %.1f ms)\n",
          2 * cpu(s2) / cpu(s1), 2 * cpu(s2) / 16 * 1e-6, cpu(s1) / 16 * 1e-6);
    }
    if (has("cli_e4/load") && has("cli_e4/run") && has("cli_e4/write")) {
      const double sim = cpu("cli_e4/run"), other = cpu("cli_e4/load") + cpu("cli_e4/write");
      std::printf(
          "simulate e4: run / (load + write), CPU           %6.2f x   >  1.00  %s"
          "   (%.1f ms vs %.1f + %.1f ms; writing %.1f ms wall with fsync)\n",
          sim / other, verdict(sim > other), sim * 1e-6, cpu("cli_e4/load") * 1e-6,
          cpu("cli_e4/write") * 1e-6, real("cli_e4/write") * 1e-6);
    }
  }

  const std::map<std::string, Figure>& f_;
};

}  // namespace

int main(int argc, char** argv) {
  // Defaults first, so that the caller's own flags (parsed later) win.
  std::vector<char*> args{argv[0]};
  static char reps[] = "--benchmark_repetitions=5";
  static char aggregates[] = "--benchmark_report_aggregates_only=true";
  static char min_time[] = "--benchmark_min_time=0.1";
  args.push_back(reps);
  args.push_back(aggregates);
  args.push_back(min_time);
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  int n = int(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  MedianCollector reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  Summary(reporter.figures).print();
  benchmark::Shutdown();
  return 0;
}
