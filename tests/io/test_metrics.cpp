// The metrics table and the success rule (io/metrics.hpp): summary.json, runs.csv and
// comparison.csv of real runs name and give every figure alike; the rule per task kind on
// constructed runs; a cell round trip with exact messages; the evaluation window of a real run.
#include <ntrailer/io/compare.hpp>
#include <ntrailer/io/metrics.hpp>
#include <ntrailer/io/output.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/sweep.hpp>

#include "short_runs.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {
using namespace ntrailer;
namespace fs = std::filesystem;

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}
// A scratch directory removed at the end of the test.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag)
      : path_(fs::temp_directory_path() / ("ntrailer-" + tag + "-" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

using ntrailer::test::kNoisy;
using ntrailer::test::kSetPoint;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) out.push_back(c);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}
std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) out.push_back(l);
  return out;
}

// The figures a table's row gives, by its header's names, as JSON values (for a comparison
// with summary.json's `metrics`).
nlohmann::json row_as_json(const std::vector<std::string>& header,
                           const std::vector<std::string>& cells) {
  const RunMetrics m = read_metric_cells(header, cells);
  nlohmann::json j = nlohmann::json::object();
  for (const MetricInfo& info : metric_table())
    j[info.name] = nlohmann::json::parse(metric_json(info, m));
  return j;
}

// The metric columns of a table: its header from `first` on, without a trailing `error`.
std::vector<std::string> metric_columns(const std::vector<std::string>& header, std::size_t first) {
  std::vector<std::string> c(header.begin() + long(first), header.end());
  if (!c.empty() && c.back() == "error") c.pop_back();
  return c;
}

TEST(Metrics, SummaryRunsCsvAndComparisonCsvNameAndGiveEveryFigureAlike) {
  const ScratchDir dir("metrics");
  write_text(dir / "noisy.yaml", kNoisy);
  write_text(dir / "sp.yaml", kSetPoint);
  const std::vector<std::string> names = metric_names();
  ASSERT_EQ(names.front(), "success");
  ASSERT_EQ(names[1], "failure");

  for (const char* base : {"noisy", "sp"}) {
    SCOPED_TRACE(base);
    // runs.csv of a two-run sweep, and summary.json of run 1 written as `sweep --run 1` does.
    const std::string sweep_text =
        std::string("name: m\nbase: ") + base + ".yaml\ndraws: 2\nseed: 3\n";
    const SweepPlan plan = parse_sweep(sweep_text, "m.yaml", dir.path().string());
    SweepOptions opt;
    opt.jobs = 1;
    run_sweep(plan, sweep_text, (dir / (std::string(base) + "-sweep")).string(), opt);
    const std::vector<std::string> csv =
        lines(read_text(dir / (std::string(base) + "-sweep") / "runs.csv"));
    ASSERT_EQ(csv.size(), 3u);
    const std::vector<std::string> header = split(csv[0]);
    EXPECT_EQ(metric_columns(header, 4), names);
    const Scenario sc1 = sweep_scenario(plan, 1);
    const RunResult r1 = run_scenario(sc1);
    write_run((dir / (std::string(base) + "-run1")).string(), sc1, r1, false);
    const nlohmann::json summary =
        nlohmann::json::parse(read_text(dir / (std::string(base) + "-run1") / "summary.json"));
    std::vector<std::string> keys;
    for (const auto& kv : summary["metrics"].items()) keys.push_back(kv.key());
    std::vector<std::string> sorted = names;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(keys, sorted);  // nlohmann's object: keys in order
    EXPECT_EQ(row_as_json(header, split(csv[2])), summary["metrics"]);
    // The figures that summary.json also gives at its top level under the same name agree.
    for (const char* name : {"converged", "final_error_norm", "saturation_fraction",
                             "omega_0_variation", "tractor_reversals", "folded"})
      EXPECT_EQ(summary[name], summary["metrics"][name]) << name;

    // comparison.csv and the kept run's summary.json: the same names, the same figures.
    CompareOptions co;
    co.controllers = {ControllerType::vfo};
    std::vector<KeptRun> kept;
    const CompareResult cr = run_comparison(
        {load_scenario_file((dir / (std::string(base) + ".yaml")).string())}, co, &kept);
    const std::string out = (dir / (std::string(base) + "-compare")).string();
    write_comparison(out, cr, kept, false);
    const std::vector<std::string> cmp = lines(read_text(out + "/comparison.csv"));
    ASSERT_EQ(cmp.size(), 2u);
    const std::vector<std::string> cheader = split(cmp[0]);
    EXPECT_EQ(
        std::vector<std::string>(cheader.begin(), cheader.begin() + 5),
        (std::vector<std::string>{"scenario", "controller", "seed_index", "seed", "refused"}));
    EXPECT_EQ(metric_columns(cheader, 5), names);
    const nlohmann::json kept_summary =
        nlohmann::json::parse(read_text(out + "/runs/" + base + "/vfo/summary.json"));
    EXPECT_EQ(row_as_json(cheader, split(cmp[1])), kept_summary["metrics"]);
    // The kept run's name says its controller (the overlay figures' label).
    EXPECT_EQ(kept_summary["name"], std::string(base) + " (vfo)");
  }
}

TEST(Metrics, TheOldNamesOfComparisonCsvAreGone) {
  // rms_error and max_error were comparison.csv's names of runs.csv's rms_position_error and
  // summary.json's max_position_error: one name each now.
  const std::vector<std::string> names = metric_names();
  for (const char* gone : {"rms_error", "max_error"})
    EXPECT_EQ(std::count(names.begin(), names.end(), gone), 0) << gone;
  for (const char* kept : {"rms_position_error", "max_position_error"})
    EXPECT_EQ(std::count(names.begin(), names.end(), kept), 1) << kept;
}

// A run that did everything right, of each kind; each test below breaks one thing.
RunSummary good(RunKind kind) {
  RunSummary s;
  s.trailers = 1;
  s.duration = 130;
  s.max_abs_beta = {0.3};
  s.converged = true;
  s.convergence_time = 20;
  switch (kind) {
    case RunKind::set_point:
      s.task = Task::set_point;
      s.tolerance = 0.02;
      break;
    case RunKind::tracking:
      s.task = Task::tracking;
      s.tolerance = 0.01;
      s.evaluation_window = 62.8;
      s.window_max_position_error = 0.004;
      break;
    case RunKind::path:
      s.task = Task::tracking;
      s.path.emplace();
      s.tolerance = 0.02;
      s.goal_error_norm = 0.005;
      break;
  }
  return s;
}

TEST(Metrics, SuccessRulePerTaskKind) {
  for (RunKind kind : {RunKind::set_point, RunKind::tracking, RunKind::path}) {
    SCOPED_TRACE(to_string(kind));
    EXPECT_EQ(run_kind(good(kind)), kind);
    EXPECT_EQ(failure_of(good(kind)), Failure::none);
    EXPECT_TRUE(succeeded(good(kind)));

    RunSummary s = good(kind);  // a folding run is `folded`, whatever else it did
    s.folded = true;
    s.folded_joints = {1};
    s.converged = false;
    s.joint_limit_violations = 12;
    EXPECT_EQ(failure_of(s), Failure::folded);
    s.folded = false;  // then the violated limit
    EXPECT_EQ(failure_of(s), Failure::limit_violated);

    s = good(kind);  // a failed step
    s.status_counts[int(ControlStatus::numerical_failure)] = 1;
    EXPECT_EQ(failure_of(s), Failure::solver_failure);
    s = good(kind);  // an NMPC solve that fell back
    s.solver.emplace();
    s.solver->status_counts[int(SolverStatus::fallback_shifted)] = 1;
    EXPECT_EQ(failure_of(s), Failure::solver_failure);
    s.solver->status_counts[int(SolverStatus::fallback_shifted)] = 0;
    s.solver->status_counts[int(SolverStatus::time_cap)] = 3;  // past its CPU budget
    EXPECT_EQ(failure_of(s), Failure::budget_exceeded);
    s.solver->status_counts[int(SolverStatus::time_cap)] = 0;
    s.solver->status_counts[int(SolverStatus::iteration_cap)] = 3;  // an iterate still applied
    EXPECT_EQ(failure_of(s), Failure::none);
  }
  // Set-point: parked within delta and staying there to the end (`converged`).
  RunSummary s = good(RunKind::set_point);
  s.converged = false;
  s.convergence_time.reset();
  EXPECT_EQ(failure_of(s), Failure::not_converged);

  // Tracking, the lap-end case: within 1 cm from 121 s of 130 on ("converged"), but 1.5 cm
  // within the reference's last full period: judged by the period, a tracking error.
  s = good(RunKind::tracking);
  s.converged = true;
  s.convergence_time = 121;
  s.window_max_position_error = 0.015;
  EXPECT_EQ(failure_of(s), Failure::tracking_error);
  // ... and the other way: it left 1 cm early in the run but never in the last period.
  s = good(RunKind::tracking);
  s.converged = false;
  s.convergence_time.reset();
  s.window_max_position_error = 0.0099;
  EXPECT_EQ(failure_of(s), Failure::none);
  s.window_max_position_error = std::nan("");
  EXPECT_EQ(failure_of(s), Failure::tracking_error);
  s.window_max_position_error.reset();
  EXPECT_EQ(failure_of(s), Failure::tracking_error);

  // Path: within delta of the goal at the end, whatever the controller said (an NMPC that
  // never reports goal_reached), and the other way round.
  s = good(RunKind::path);
  s.converged = false;
  EXPECT_EQ(failure_of(s), Failure::none);
  s.converged = true;
  s.goal_error_norm = 0.05;
  EXPECT_EQ(failure_of(s), Failure::goal_not_reached);
}

TEST(Metrics, EveryFailureHasANameThatReadsBack) {
  for (int f = 0; f < kFailureCount; ++f)
    EXPECT_EQ(parse_failure(to_string(Failure(f))), Failure(f)) << f;
  EXPECT_EQ(std::string(to_string(Failure::none)), "");
  EXPECT_EQ(std::string(to_string(Failure::goal_not_reached)), "goal_not_reached");
  EXPECT_FALSE(parse_failure("fold"));
}

TEST(Metrics, CellsReadBackExactlyAndBadCellsAreNamed) {
  RunMetrics m;
  m.success = false;
  m.failure = Failure::tracking_error;
  m.convergence_time = 0.1 + 0.2;
  m.final_e_x = -1e-300;
  m.tractor_reversals = 41;
  m.max_position_error = 0.0123456789012345;
  for (const MetricInfo& info : metric_table()) {
    RunMetrics back;
    read_metric_cell(info, metric_cell(info, m), back);
    EXPECT_EQ(metric_cell(info, back), metric_cell(info, m)) << info.name;
    EXPECT_EQ(metric_json(info, back), metric_json(info, m)) << info.name;
  }
  const auto message = [](const char* name, const std::string& cell) {
    for (const MetricInfo& info : metric_table())
      if (std::string(info.name) == name) try {
          RunMetrics r;
          read_metric_cell(info, cell, r);
        } catch (const Error& e) {
          EXPECT_EQ(e.kind(), ErrorKind::invalid_input);
          return std::string(e.what());
        }
    return std::string("(accepted)");
  };
  EXPECT_EQ(message("success", "2"), "success: must be 0 or 1 (got '2')");
  EXPECT_EQ(message("tractor_reversals", "4.5"),
            "tractor_reversals: must be an integer (got '4.5')");
  EXPECT_EQ(message("final_error_norm", ""), "final_error_norm: must be a finite number (got '')");
  EXPECT_EQ(message("final_error_norm", "0.1x"),
            "final_error_norm: must be a finite number (got '0.1x')");
  EXPECT_EQ(message("failure", "fold"),
            "failure: must name a failure reason or be empty (got 'fold')");
  EXPECT_EQ(message("convergence_time", ""), "(accepted)");
  // A column missing from a table is named.
  try {
    read_metric_cells({"success"}, {"1"});
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "failure: column missing");
  }
}

TEST(Metrics, TheEvaluationWindowIsTheReferencesLastPeriodOrDeclared) {
  Scenario sc = parse_scenario(kNoisy);
  // Circle, omega 0.2: period 2 pi / 0.2 = 31.4 s, longer than the 1 s run: the run after the
  // settling time (default half the duration).
  EXPECT_NEAR(*reference_period(sc), 2 * M_PI / 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(*evaluation_window(sc), 0.5);
  // 40 s: the period fits in the run but not after the settling time (20 s): the 20 s after it.
  std::string yaml = kNoisy;
  yaml.replace(yaml.find("duration: 1.0"), 13, "duration: 40.0");
  EXPECT_DOUBLE_EQ(*evaluation_window(parse_scenario(yaml)), 20);
  // 80 s: the last full period, [48.6, 80] s, lies after the settling time (40 s).
  yaml = kNoisy;
  yaml.replace(yaml.find("duration: 1.0"), 13, "duration: 80.0");
  EXPECT_NEAR(*evaluation_window(parse_scenario(yaml)), 2 * M_PI / 0.2, 1e-12);
  // Lissajous w_x / w_y = 0.3 / 0.2 = 3 / 2: x repeats after 3 turns, 2 pi 3 / 0.3 = 62.8 s.
  yaml = kNoisy;
  yaml.replace(yaml.find("{type: circle, radius: 0.5, omega: 0.2}"), 39,
               "{type: lissajous, ax: 0.5, ay: 0.5, wx: 0.3, wy: 0.2}");
  EXPECT_NEAR(*reference_period(parse_scenario(yaml)), 2 * M_PI * 3 / 0.3, 1e-9);
  EXPECT_FALSE(evaluation_window(parse_scenario(kSetPoint)));

  // A real run: the window's largest position error is the largest ||(e_x, e_y)|| over the
  // instants t >= duration - window (perfect sensing: the logged error is the true one).
  yaml = kNoisy;
  yaml.replace(yaml.find("seed: 7"), std::string::npos, "summary: {evaluation_window: 0.2}\n");
  sc = parse_scenario(yaml);
  EXPECT_DOUBLE_EQ(*evaluation_window(sc), 0.2);
  const RunResult r = run_scenario(sc);
  const std::vector<double> t = r.trajectory.column_values("t"),
                            ex = r.trajectory.column_values("e_x"),
                            ey = r.trajectory.column_values("e_y");
  double worst = 0;
  int instants = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= 0.8 - 1e-12) worst = std::max(worst, std::hypot(ex[k], ey[k])), ++instants;
  EXPECT_EQ(instants, 21);  // t = 0.80, 0.81, ..., 1.00
  ASSERT_TRUE(r.summary.window_max_position_error);
  EXPECT_EQ(*r.summary.window_max_position_error, worst);
  EXPECT_EQ(r.summary.tolerance, 0.01);
  EXPECT_EQ(failure_of(r.summary) == Failure::none, worst <= 0.01);

  // Longer than the run: refused with the key.
  yaml.replace(yaml.find("evaluation_window: 0.2"), 22, "evaluation_window: 2.0");
  try {
    parse_scenario(yaml);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "summary.evaluation_window: must lie in (0, simulation.duration] (got 2)");
  }
}

TEST(Metrics, OutputsMdListsEveryFigure) {
  const std::string doc =
      read_text(std::filesystem::path(NTRAILER_SCENARIO_DIR) / ".." / "docs" / "outputs.md");
  for (const std::string& name : metric_names())
    EXPECT_NE(doc.find("| `" + name + "` |"), std::string::npos) << name;
  for (int f = 1; f < kFailureCount; ++f)
    EXPECT_NE(doc.find(std::string("`") + to_string(Failure(f)) + "`"), std::string::npos)
        << to_string(Failure(f));
}

}  // namespace

namespace {
CompareRow compare_row(ControllerType type, int seed, Failure failure) {
  CompareRow r;
  r.scenario = "e4";
  r.controller = type;
  r.seed_index = seed;
  r.failure = failure;
  r.success = failure == Failure::none;
  return r;
}
}  // namespace

TEST(Metrics, FailuresStandBesideTheSuccessRateInComparisonMdAndTheConsole) {
  CompareResult r;
  r.scenarios = {"e4"};
  r.controllers = {ControllerType::vfo, ControllerType::nmpc, ControllerType::lqr};
  r.settling = {"t >= 35 s"};
  r.rows = {compare_row(ControllerType::vfo, 0, Failure::none),
            compare_row(ControllerType::vfo, 1, Failure::none),
            compare_row(ControllerType::nmpc, 0, Failure::folded),
            compare_row(ControllerType::nmpc, 1, Failure::tracking_error),
            compare_row(ControllerType::nmpc, 2, Failure::folded),
            compare_row(ControllerType::lqr, 0, Failure::none)};
  r.rows.back().refused = "lqr cannot";
  r.rows.back().success = false;
  EXPECT_EQ(comparison_console_summary(r),
            "  e4 / vfo: 2/2 succeeded\n"
            "  e4 / nmpc: 0/3 succeeded (folded 2, tracking_error 1)\n"
            "  e4 / lqr: refused: lqr cannot\n");
  const std::string md = comparison_markdown(r);
  EXPECT_NE(md.find("| vfo | 2 | 100 % | - |"), std::string::npos) << md;
  EXPECT_NE(md.find("| nmpc | 3 | 0 % | folded 2, tracking_error 1 |"), std::string::npos) << md;
  // comparison.csv: the reason in its column, empty for a success and for a refusal.
  const std::vector<std::string> csv = lines(comparison_csv(r));
  ASSERT_EQ(csv.size(), 7u);
  const std::vector<std::string> header = split(csv[0]);
  const auto col = std::find(header.begin(), header.end(), "failure") - header.begin();
  const std::vector<std::string> want = {"", "", "folded", "tracking_error", "folded", ""};
  for (std::size_t k = 0; k < want.size(); ++k)
    EXPECT_EQ(split(csv[k + 1])[std::size_t(col)], want[k]) << csv[k + 1];
}
