// The sweep: file parsing and its messages, grid order and common random numbers, percentiles,
// byte-identical results for every thread count, the data-safety rules (no clobbering, stop
// keeps the finished runs, resume continues to the same bytes).
#include <ntrailer/io/output.hpp>
#include <ntrailer/io/sweep.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {
using namespace ntrailer;
namespace fs = std::filesystem;

// A small sweep: E2A cut to 12 s (a run is a few ms), 2 x 2 grid, 3 draws each.
const char* const kSweep = R"(
name: small
base: e2a
draws: 3
seed: 9
grid:
  - path: controller.eta
    values: [0.6, 0.8]
  - paths: [simulation.duration]
    values: [12.0, 8.0]
random:
  - {path: initial.theta, uniform: [-0.3, 0.3]}
  - {path: "initial.beta[*]", normal: [0, 0.05]}
)";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("ntrailer-test-sweep-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(d);
  return d;
}

TEST(SweepPlan, GridOrderAndCommonRandomNumbers) {
  const SweepPlan p = parse_sweep(kSweep, "small.yaml");
  EXPECT_EQ(p.grid_points(), 4);
  EXPECT_EQ(p.total_runs(), 12);
  const std::vector<std::string> cols = p.parameter_columns();
  ASSERT_EQ(cols.size(), 6u);  // eta, duration, theta, beta[0..2]
  EXPECT_EQ(cols[4], "initial.beta[1]");
  // Run i = group * draws + draw; the last axis varies fastest.
  std::vector<std::string> v5, v11;
  const Scenario s5 = sweep_scenario(p, 5, &v5);     // group 1 = (eta 0.6, 8 s), draw 2
  const Scenario s11 = sweep_scenario(p, 11, &v11);  // group 3 = (eta 0.8, 8 s), draw 2
  EXPECT_EQ(v5[0], "0.6");
  EXPECT_EQ(v5[1], "8.0");
  EXPECT_DOUBLE_EQ(s5.controller.vfo.eta, 0.6);
  EXPECT_DOUBLE_EQ(s5.simulation.duration, 8.0);
  EXPECT_EQ(v11[0], "0.8");
  // The same draw index gets the same random values and noise seed at every grid point.
  for (std::size_t i = 2; i < v5.size(); ++i) EXPECT_EQ(v5[i], v11[i]);
  EXPECT_EQ(s5.testbed.seed, s11.testbed.seed);
  EXPECT_DOUBLE_EQ(s5.initial_posture.theta, std::stod(v5[2]));
  EXPECT_GE(s5.initial_posture.theta, -0.3);
  EXPECT_LE(s5.initial_posture.theta, 0.3);
  std::vector<std::string> v4;
  sweep_scenario(p, 4, &v4);
  EXPECT_NE(v4[2], v5[2]);  // another draw
}

TEST(SweepPlan, BadFilesAreRefusedWithThePath) {
  auto message = [](const std::string& text) {
    try {
      parse_sweep(text, "s.yaml");
    } catch (const SweepError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(
      message("base: e2a\ndraw: 3\n"),
      "draw: is not a known key; known keys: name, base, draws, seed, grid, random (got 'draw')");
  EXPECT_EQ(message("draws: 3\n"),
            "base: is required: a built-in scenario name or a scenario file (got nothing)");
  EXPECT_EQ(message("base: e2a\ndraws: 0\n"), "draws: must be an integer in [1, 1e9] (got 0)");
  EXPECT_EQ(message("base: e2a\nrandom:\n  - {path: initial.theta, uniform: [1, 0]}\n"),
            "random[0].uniform: needs a <= b (got [1, 0])");
  EXPECT_EQ(message("base: e2a\nrandom:\n  - {path: \"initial.theta[*]\", uniform: [0, 1]}\n"),
            "random[0].path: must name a list of the base scenario (got 'initial.theta[*]')");
  // A path that makes the scenario invalid is found at load time, through run 0.
  EXPECT_EQ(message("base: e2a\ngrid:\n  - {path: controller.k_q, values: [1]}\n"),
            "s.yaml: run 0: controller.k_q: is not a known key; did you mean 'k_a'? (got 'k_q')");
  EXPECT_EQ(message("base: e2a\ngrid:\n  - {path: \"initial.beta[7]\", values: [1]}\n"),
            "s.yaml: run 0: initial.beta[7]: index 7 is past the end of 'beta' (3 entries)");
}

// A sweep file follows the scenario file's text rules: NUL bytes and every ill-formed UTF-8
// class (a stray byte, an overlong, an encoded surrogate, a truncated sequence) are refused with
// the offset, before YAML or the JSON writer of runs.csv ever sees them.
TEST(SweepPlan, BinaryAndNonUtf8TextIsRefusedWithTheOffset) {
  auto message = [](const std::string& text) {
    try {
      parse_sweep(text, "s.yaml");
    } catch (const SweepError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message(std::string("base: e2a\0\n", 11)),
            "s.yaml: is binary (a NUL byte at offset 9); expected a YAML text file");
  EXPECT_EQ(message("base: e2a\nname: \xff\n"), "s.yaml: is not UTF-8 text (byte offset 16)");
  EXPECT_EQ(message("base: e2a\nname: \xc0\xaf\n"), "s.yaml: is not UTF-8 text (byte offset 16)");
  EXPECT_EQ(message("base: e2a\nname: \xed\xa0\x80\n"),
            "s.yaml: is not UTF-8 text (byte offset 16)");
  EXPECT_EQ(message("base: e2a\nname: \xe2\x82"), "s.yaml: is not UTF-8 text (byte offset 16)");
  EXPECT_EQ(message("base: e2a\nname: caf\xc3\xa9\n"), "accepted");
}

TEST(SweepPlan, InvalidDrawsBecomeRowsWithTheirError) {
  // L_h drawn around 0 can hit a forbidden value; the run is reported, not fatal.
  const SweepPlan p = parse_sweep(R"(
base: e2a
draws: 2
grid:
  - {path: "vehicle.trailers[1].hitch_offset", values: [0.048, 0.0]}
  - {path: simulation.duration, values: [2.0]}
)",
                                  "s.yaml");
  const SweepRow ok = run_sweep_run(p, 0), bad = run_sweep_run(p, 2);
  EXPECT_TRUE(ok.error.empty());
  EXPECT_EQ(
      bad.error,
      "vehicle.trailers[1].hitch_offset: must be non-zero for a non-standard N-trailer (got 0)");
  EXPECT_FALSE(bad.success);
  EXPECT_NE(sweep_csv_row(bad).find("must be non-zero"), std::string::npos);
}

TEST(Percentile, LinearBetweenOrderStatistics) {
  // Sorted {1, 2, 3, 4}: position p/100 * 3; p50 -> 1.5 -> 2.5, p25 -> 0.75 -> 1.75.
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 50), 2.5);
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 25), 1.75);
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 0), 1);
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 100), 4);
  EXPECT_TRUE(std::isnan(percentile({}, 50)));
}

TEST(RunSweep, SameBytesForEveryThreadCount) {
  const SweepPlan p = parse_sweep(kSweep, "small.yaml");
  const fs::path d1 = fresh_dir("j1"), d3 = fresh_dir("j3");
  SweepOptions o;
  o.jobs = 1;
  const SweepReport r1 = run_sweep(p, kSweep, d1.string(), o);
  o.jobs = 3;
  const SweepReport r3 = run_sweep(p, kSweep, d3.string(), o);
  EXPECT_TRUE(r1.complete && r3.complete);
  EXPECT_EQ(r3.jobs, 3);
  EXPECT_EQ(slurp(d1 / "runs.csv"), slurp(d3 / "runs.csv"));
  EXPECT_EQ(slurp(d1 / "aggregate.json"), slurp(d3 / "aggregate.json"));
  EXPECT_EQ(slurp(d1 / "sweep.yaml"), kSweep);
  // 12 rows + header, and the aggregate has one group per grid point.
  const std::string csv = slurp(d1 / "runs.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 13);
  const std::string agg = slurp(d1 / "aggregate.json");
  EXPECT_NE(agg.find("\"complete\": true"), std::string::npos);
  EXPECT_NE(agg.find("\"group\": 3"), std::string::npos);
  fs::remove_all(d1);
  fs::remove_all(d3);
}

TEST(RunSweep, NeverClobbersWithoutForce) {
  const SweepPlan p = parse_sweep(kSweep, "small.yaml");
  const fs::path d = fresh_dir("clobber");
  fs::create_directories(d);
  { std::ofstream(d / "runs.csv") << "precious\n"; }
  try {
    run_sweep(p, kSweep, d.string(), SweepOptions{});
    FAIL() << "replaced an earlier sweep";
  } catch (const OutputError& e) {
    EXPECT_EQ(std::string(e.what()),
              d.string() +
                  ": holds the results of an earlier sweep; pass --resume to continue it "
                  "or --force to replace it");
  }
  EXPECT_EQ(slurp(d / "runs.csv"), "precious\n");
  SweepOptions force;
  force.force = true;
  EXPECT_TRUE(run_sweep(p, kSweep, d.string(), force).complete);
  EXPECT_NE(slurp(d / "runs.csv"), "precious\n");
  // A resume of a different sweep is refused.
  SweepOptions resume;
  resume.resume = true;
  const std::string other = std::string(kSweep) + "# changed\n";
  EXPECT_THROW(run_sweep(parse_sweep(other, "small.yaml"), other, d.string(), resume), SweepError);
  fs::remove_all(d);
}

TEST(RunSweep, StopKeepsFinishedRunsAndResumeCompletesToTheSameBytes) {
  // 60 runs of 40 s on one thread take far longer than the first progress call (0.2 s), which
  // raises the stop flag as a signal handler would.
  const std::string text =
      "base: e2a\ndraws: 60\nseed: 1\nrandom:\n"
      "  - {path: initial.theta, uniform: [-0.3, 0.3]}\n";
  const SweepPlan p = parse_sweep(text, "stop.yaml");
  const fs::path d = fresh_dir("stop"), ref = fresh_dir("stop-ref");
  std::atomic<bool> stop{false};
  SweepOptions o;
  o.jobs = 1;
  o.stop = &stop;
  o.progress = [&](long, long, double) { stop = true; };
  const SweepReport part = run_sweep(p, text, d.string(), o);
  EXPECT_FALSE(part.complete);
  EXPECT_LT(part.finished, 60);
  const std::string partial = slurp(d / "runs.csv");
  EXPECT_EQ(long(std::count(partial.begin(), partial.end(), '\n')), part.finished + 1);
  EXPECT_NE(slurp(d / "aggregate.json").find("\"complete\": false"), std::string::npos);

  SweepOptions resume;
  resume.resume = true;
  resume.jobs = 2;
  const SweepReport rest = run_sweep(p, text, d.string(), resume);
  EXPECT_TRUE(rest.complete);
  EXPECT_EQ(rest.resumed, part.finished);
  EXPECT_EQ(rest.ran, 60 - part.finished);
  SweepOptions once;
  once.jobs = 2;
  run_sweep(p, text, ref.string(), once);
  EXPECT_EQ(slurp(d / "runs.csv"), slurp(ref / "runs.csv"));
  EXPECT_EQ(slurp(d / "aggregate.json"), slurp(ref / "aggregate.json"));
  fs::remove_all(d);
  fs::remove_all(ref);
}

}  // namespace
