// ntrailer compare (io/compare.hpp): the controller list's messages, refusals as rows, common
// random numbers, byte-determinism across threads, the files, and the CLI's exit codes.
#include <ntrailer/io/compare.hpp>
#include <ntrailer/io/run.hpp>

#include "../cli/cli_runner.hpp"
#include "short_runs.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace {
using namespace ntrailer;
using ntrailer::test::run_cli;
using ntrailer::test::ScratchDir;

using ntrailer::test::kNoisy;
using ntrailer::test::kSetPoint;

std::string message_of(const std::string& list) {
  try {
    parse_controller_list(list);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_input);
    return e.what();
  }
  return "(accepted)";
}

TEST(Compare, ControllerListMessages) {
  EXPECT_EQ(message_of("vfo,nmpc,lqr,pure_pursuit"), "(accepted)");
  EXPECT_EQ(parse_controller_list("lqr,vfo"),
            (std::vector<ControllerType>{ControllerType::lqr, ControllerType::vfo}));
  EXPECT_EQ(message_of("vfo,nmcp"),
            "--controllers: must name vfo, nmpc, lqr or pure_pursuit; did you mean 'nmpc'? (got "
            "'nmcp')");
  EXPECT_EQ(message_of("mpc-ipopt"),
            "--controllers: must name vfo, nmpc, lqr or pure_pursuit (got 'mpc-ipopt')");
  EXPECT_EQ(message_of(""),
            "--controllers: must be a comma-separated list of vfo, nmpc, lqr, pure_pursuit "
            "without empty entries (got '')");
  EXPECT_EQ(message_of("vfo,,lqr"),
            "--controllers: must be a comma-separated list of vfo, nmpc, lqr, pure_pursuit "
            "without empty entries (got 'vfo,,lqr')");
  EXPECT_EQ(message_of("vfo,lqr,vfo"),
            "--controllers: must name each controller once (got 'vfo' twice)");
}

TEST(Compare, ATypeThatRefusesTheTaskIsARowWithItsReason) {
  CompareOptions o;
  o.controllers = {ControllerType::vfo, ControllerType::lqr, ControllerType::pure_pursuit};
  const CompareResult r = run_comparison({parse_scenario(kSetPoint)}, o);
  ASSERT_EQ(r.rows.size(), 3u);
  EXPECT_EQ(r.rows[0].refused, "");
  EXPECT_EQ(r.rows[0].step_cpu_seconds.size(), 101u);  // t = 0, 0.01, ..., 1
  EXPECT_EQ(r.rows[1].refused,
            "controller.type: lqr cannot do the set-point task: no smooth static feedback "
            "stabilises a nonholonomic vehicle at a point (Brockett); give a path to the goal "
            "(controller.task: path) (got 'lqr')");
  EXPECT_NE(r.rows[2].refused.find("pure_pursuit cannot do the set-point task"), std::string::npos);
  // The refused rows say so in the CSV and carry no metrics.
  const std::string csv = comparison_csv(r);
  EXPECT_NE(csv.find("\nsp,lqr,0,0,controller.type: lqr cannot"), std::string::npos) << csv;
  EXPECT_NE(comparison_markdown(r).find("| lqr | refused: controller.type: lqr cannot"),
            std::string::npos);
}

TEST(Compare, OptionsAreChecked) {
  const std::vector<Scenario> one{parse_scenario(kSetPoint)};
  auto message = [&](const std::vector<Scenario>& s, const CompareOptions& o) {
    try {
      run_comparison(s, o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  CompareOptions o;
  o.seeds = 0;
  EXPECT_EQ(message(one, o), "--seeds: must be an integer in [1, 100000] (got 0)");
  o.seeds = 1;
  o.controllers.clear();
  EXPECT_EQ(message(one, o), "--controllers: must name at least one controller (got none)");
  o = CompareOptions{};
  EXPECT_EQ(message({}, o), "SCENARIO: must name at least one scenario (got none)");
  EXPECT_EQ(message({one[0], one[0]}, o),
            "SCENARIO: must name each scenario once (the tables are keyed by name) (got 'sp' "
            "twice)");
}

// Common random numbers: seed k is the same for every controller, distinct across k (k = 0 the
// scenario's own); a scenario without testbed models has no noise and runs once.
TEST(Compare, SeedsAreCommonToTheControllersAndOnlyNoisyScenariosRepeat) {
  CompareOptions o;
  o.controllers = {ControllerType::vfo, ControllerType::pure_pursuit};
  o.seeds = 3;
  const CompareResult r = run_comparison({parse_scenario(kSetPoint), parse_scenario(kNoisy)}, o);
  std::size_t sp = 0;
  std::set<std::uint64_t> seeds;
  for (const CompareRow& row : r.rows) {
    if (row.scenario == "sp") {
      ++sp;
      continue;
    }
    seeds.insert(row.seed);
    for (const CompareRow& other : r.rows)
      if (other.scenario == "noisy" && other.seed_index == row.seed_index) {
        EXPECT_EQ(other.seed, row.seed);
      }
    if (row.seed_index == 0) {
      EXPECT_EQ(row.seed, 7u);
    }
  }
  EXPECT_EQ(sp, 2u);  // vfo and pure_pursuit (refused), one seed each
  EXPECT_EQ(seeds.size(), 3u);
  // Different noise gives different runs of the same controller.
  std::set<double> finals;
  for (const CompareRow& row : r.rows)
    if (row.scenario == "noisy" && row.controller == ControllerType::vfo)
      finals.insert(row.final_error_norm);
  EXPECT_EQ(finals.size(), 3u);
}

TEST(Compare, TablesAreTheSameBytesWhateverTheThreads) {
  CompareOptions o;
  o.controllers = {ControllerType::vfo, ControllerType::lqr};
  o.seeds = 4;
  const std::vector<Scenario> s{parse_scenario(kNoisy), parse_scenario(kSetPoint)};
  o.jobs = 1;
  const CompareResult a = run_comparison(s, o);
  o.jobs = 3;
  const CompareResult b = run_comparison(s, o);
  EXPECT_EQ(comparison_csv(a), comparison_csv(b));
  EXPECT_EQ(comparison_markdown(a), comparison_markdown(b));
  EXPECT_EQ(a.rows.size(), 4u * 2 + 2u);
}

TEST(Compare, TheCommandWritesItsFilesAndRefusesHostileInput) {
  const ScratchDir dir("compare");
  ntrailer::test::write_text(dir / "sp.yaml", kSetPoint);
  ntrailer::test::write_text(dir / "noisy.yaml", kNoisy);
  const std::string out = (dir / "out").string();
  const std::string sp = (dir / "sp.yaml").string(), noisy = (dir / "noisy.yaml").string();
  auto r = run_cli(dir, {"compare", "-o", out, "--no-figures", "--seeds", "2", "--jobs", "2",
                         "--controllers", "vfo,lqr", sp, noisy});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"comparison.csv", "comparison.md", "timing.json", "timing.md",
                        "runs/sp/vfo/summary.json", "runs/noisy/vfo/trajectory.csv"})
    EXPECT_TRUE(std::filesystem::exists(dir / ("out/" + std::string(f)))) << f;
  // lqr refuses the set-point task: no run of it is kept.
  EXPECT_FALSE(std::filesystem::exists(dir / "out/runs/sp/lqr"));
  const std::string csv = ntrailer::test::read_text(dir / "out/comparison.csv");
  // The same command again into another directory: the same bytes.
  r = run_cli(dir, {"compare", "-o", (dir / "again").string(), "--no-figures", "--seeds", "2",
                    "--controllers", "vfo,lqr", sp, noisy});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ntrailer::test::read_text(dir / "again/comparison.csv"), csv);
  EXPECT_EQ(ntrailer::test::read_text(dir / "again/comparison.md"),
            ntrailer::test::read_text(dir / "out/comparison.md"));

  const std::vector<std::pair<std::vector<std::string>, std::string>> bad{
      {{"compare", "-o", out, "--force", "--controllers", "vfo,nmcp", sp},
       "--controllers: must name vfo, nmpc, lqr or pure_pursuit; did you mean 'nmpc'? (got "
       "'nmcp')"},
      {{"compare", "-o", out, "--force", "--controllers", "", sp},
       "--controllers: must be a comma-separated list of vfo, nmpc, lqr, pure_pursuit without "
       "empty entries (got '')"},
      {{"compare", "-o", out, "--force", "--controllers", "lqr,lqr", sp},
       "--controllers: must name each controller once (got 'lqr' twice)"},
      {{"compare", "-o", out, "--force", "--seeds", "0", sp},
       "ntrailer: --seeds: must be a whole number in [1, 100000] (got '0')"},
      {{"compare", "-o", out, "--force", "--seeds", "-1", sp},
       "ntrailer: --seeds: must be a whole number in [1, 100000] (got '-1')"},
      {{"compare", "-o", out, "--force", "--seeds", "1e12", sp},
       "ntrailer: --seeds: must be a whole number in [1, 100000] (got '1e12')"},
      {{"compare", "-o", out, "--force", (dir / "missing.yaml").string()},
       (dir / "missing.yaml").string() + ": cannot be opened"},
      {{"compare", "-o", out, "--force", sp, sp},
       "SCENARIO: must name each scenario once (the tables are keyed by name) (got 'sp' "
       "twice)"},
      {{"compare", "-o", out, sp},
       "ntrailer: " + out + ": holds an earlier comparison; pass --force to replace it"},
      {{"compare", "-o", "/proc/ntrailer-compare", sp},
       "ntrailer: -o: cannot write into '/proc/ntrailer-compare' (No such file or directory)"},
  };
  for (const auto& [args, line] : bad) {
    const auto b = run_cli(dir, args);
    EXPECT_EQ(b.exit_code, 2) << line;
    EXPECT_EQ(b.err_lines(), std::vector<std::string>{line}) << b.err;
  }
}

// Every type runs every task it accepts through `ntrailer simulate` (0.5 s at 20 Hz; a short NMPC
// horizon), and summary.json names it; the types that refuse the set-point exit 2 with one line.
TEST(Compare, EveryTypeSimulatesEveryTaskItAcceptsThroughTheCli) {
  const ScratchDir dir("compare-types");
  const std::string timing = "simulation: {duration: 0.5, control_period: 0.05, substeps: 2}\n";
  auto quick = [&](std::string text) {
    text = text.substr(0, text.find("simulation:")) + timing;
    const std::string at = "controller:\n";
    return text.insert(text.find(at) + at.size(), "  nmpc: {horizon: 6, step: 0.2}\n");
  };
  const std::string path = R"(name: pa
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.048}
controller:
  task: path
  k_a: 2.0
  k_p: 1.0
  eta: 0.8
  sigma: 1
  epsilon: 0.01
  w: 0.0316227766
  delta: 0.02
reference:
  path: {waypoints: [[-0.8, 0.0, 0.0], [-0.6, 0.0], [-0.5, 0.02]]}
initial: {beta: [0], theta: 0.0, x: -0.8, y: 0.0}
simulation: {duration: 1.0}
)";
  // Each task once more with a joint limit (the guard's factor only: LQR, pure pursuit and paths
  // refuse the pull-up), which every type but NMPC holds inside the joint guard and NMPC as a
  // constraint of its own.
  auto limited = [](std::string text) {
    const std::string trailer = "hitch_offset: 0.048}";
    text.replace(text.find(trailer), trailer.size(), "hitch_offset: 0.048, joint_limit: 0.6}");
    const std::string at = "controller:\n";
    return text.insert(text.find(at) + at.size(), "  joint_guard: {recovery: false}\n");
  };
  const std::vector<std::pair<std::string, std::string>> tasks{
      {"set_point", quick(kSetPoint)},
      {"tracking", quick(kNoisy)},
      {"path", quick(path)},
      {"set_point-limited", limited(quick(kSetPoint))},
      {"tracking-limited", limited(quick(kNoisy))},
      {"path-limited", limited(quick(path))}};
  for (const auto& [task, text] : tasks)
    for (const char* type : {"vfo", "nmpc", "lqr", "pure_pursuit"}) {
      std::string t = text;
      t.insert(t.find("controller:\n") + 12, std::string("  type: ") + type + "\n");
      const std::string file = (dir / (task + "-" + type + ".yaml")).string();
      ntrailer::test::write_text(file, t);
      const std::string out = (dir / (task + "-" + type)).string();
      const auto r = run_cli(dir, {"simulate", file, "-q", "-o", out});
      const bool refused = task.rfind("set_point", 0) == 0 &&
                           (std::string(type) == "lqr" || std::string(type) == "pure_pursuit");
      if (refused) {
        EXPECT_EQ(r.exit_code, 2) << type;
        ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
        EXPECT_EQ(r.err_lines()[0].rfind(std::string("controller.type: ") + type + " cannot", 0),
                  0u)
            << r.err;
        continue;
      }
      ASSERT_EQ(r.exit_code, 0) << task << " " << type << ": " << r.err;
      const std::string summary = ntrailer::test::read_text(out + "/summary.json");
      EXPECT_NE(summary.find(std::string("\"controller_type\": \"") + type + "\""),
                std::string::npos)
          << task << " " << type;
      // The NMPC adds its solver outcome (instants per status, iterations); the others do not.
      if (std::string(type) == "nmpc") {
        EXPECT_NE(summary.find("\"solver\": {"), std::string::npos) << summary;
        EXPECT_NE(summary.find("\"max_iterations\": "), std::string::npos);
      } else {
        EXPECT_EQ(summary.find("\"solver\": {"), std::string::npos) << type;
      }
      // Every row has the header's fields; the guard's k_g and mode exactly where a guard runs,
      // and its figures in summary.json with them; NMPC's limits are its constraints.
      const bool has_limits = task.find("limited") != std::string::npos;
      const bool guarded = has_limits && std::string(type) != "nmpc";
      const std::string csv = ntrailer::test::read_text(out + "/trajectory.csv");
      std::vector<std::size_t> fields;
      for (std::size_t at = 0, end; (end = csv.find('\n', at)) != std::string::npos; at = end + 1)
        fields.push_back(
            std::size_t(std::count(csv.begin() + long(at), csv.begin() + long(end), ',')));
      ASSERT_GE(fields.size(), 2u) << task << " " << type;
      for (std::size_t r = 1; r < fields.size(); ++r)
        ASSERT_EQ(fields[r], fields[0]) << task << " " << type << ": row " << r;
      const std::string header = csv.substr(0, csv.find('\n'));
      EXPECT_EQ(header.find(",k_g,") != std::string::npos, guarded) << task << " " << type;
      EXPECT_EQ(header.size() >= 12 && header.compare(header.size() - 12, 12, ",status,mode") == 0,
                guarded)
          << header;
      EXPECT_EQ(summary.find("\"violations\": ") != std::string::npos, has_limits) << summary;
      EXPECT_EQ(summary.find("\"pull_ups\": ") != std::string::npos, guarded) << summary;
      EXPECT_EQ(summary.find("\"held_by\": \"nmpc_constraints\"") != std::string::npos,
                has_limits && !guarded)
          << summary;
    }
}

// An NMPC run logs its solver per instant (trajectory.csv's solver_status and solver_iterations,
// whose counts are summary.json's solver block), and summary.feedback_error: false drops the
// testbed's twin: the twin only observes, so the run is the same bit for bit, without the two
// feedback-error figures.
TEST(Compare, TheNmpcLogsItsSolverPerInstantAndTheFeedbackTwinOnlyObserves) {
  std::string text = kNoisy;
  text = text.substr(0, text.find("simulation:")) +
         "simulation: {duration: 0.6, control_period: 0.04, substeps: 2}\n" +
         text.substr(text.find("seed:"));
  text.insert(text.find("controller:\n") + 12, "  type: nmpc\n  nmpc: {horizon: 6, step: 0.2}\n");
  for (const bool nmpc : {true, false}) {
    std::string t = nmpc ? text : kNoisy;
    const RunResult with = run_scenario(parse_scenario(t));
    const RunResult without =
        run_scenario(parse_scenario(t + "summary: {feedback_error: false}\n"));
    ASSERT_EQ(with.trajectory.columns, without.trajectory.columns);
    ASSERT_EQ(with.trajectory.values.size(), without.trajectory.values.size());
    for (std::size_t i = 0; i < with.trajectory.values.size(); ++i)
      ASSERT_EQ(
          std::memcmp(&with.trajectory.values[i], &without.trajectory.values[i], sizeof(double)), 0)
          << "value " << i;
    EXPECT_EQ(with.trajectory.status, without.trajectory.status);
    EXPECT_TRUE(with.summary.rms_omega_0_feedback_error.has_value());
    EXPECT_TRUE(with.summary.rms_omega_0c_feedback_error.has_value());
    EXPECT_FALSE(without.summary.rms_omega_0_feedback_error.has_value());
    EXPECT_FALSE(without.summary.rms_omega_0c_feedback_error.has_value());
    // The other testbed figures do not need the twin.
    EXPECT_EQ(with.summary.rms_estimation_position_error,
              without.summary.rms_estimation_position_error);

    const TrajectoryTable& tab = with.trajectory;
    const bool has_columns =
        std::find(tab.columns.begin(), tab.columns.end(), "solver_status") != tab.columns.end();
    EXPECT_EQ(has_columns, nmpc);
    if (!nmpc) continue;
    // The solver's columns come last among the numbers, in this order.
    ASSERT_GE(tab.columns.size(), 2u);
    EXPECT_EQ(tab.columns[tab.columns.size() - 2], "solver_status");
    EXPECT_EQ(tab.columns.back(), "solver_iterations");
    ASSERT_TRUE(with.summary.solver.has_value());
    std::size_t counts[kSolverStatusCount]{};
    int max_iterations = 0;
    for (std::size_t r = 0; r < tab.rows(); ++r) {
      const double code = tab.at(r, tab.column("solver_status"));
      ASSERT_TRUE(code >= 0 && code < kSolverStatusCount && code == std::floor(code)) << code;
      ++counts[int(code)];
      max_iterations = std::max(max_iterations, int(tab.at(r, tab.column("solver_iterations"))));
    }
    for (int k = 0; k < kSolverStatusCount; ++k)
      EXPECT_EQ(counts[k], with.summary.solver->status_counts[k]) << to_string(SolverStatus(k));
    EXPECT_EQ(max_iterations, with.summary.solver->max_iterations);
    EXPECT_GT(counts[int(SolverStatus::solved)], 0u);
  }
  try {
    parse_scenario(kNoisy + "summary: {feedback_error: 3}\n");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "summary.feedback_error: must be true or false (got 3)");
  }
}

}  // namespace
