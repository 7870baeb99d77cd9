// Controllers side by side (`ntrailer compare`): every scenario run with every controller type
// (the scenario with controller.type replaced, every other key the same: the same plant, sensors,
// drives, wheel scaling and timing), over K noise seeds with common random numbers (seed k is the
// same for every controller), on J threads. A type that refuses a scenario's task is a row of its
// own with the one-line reason, not an error. comparison.csv and comparison.md are byte-for-byte
// the same whatever the threads; the CPU times of the control steps go to timing.json and
// timing.md only.
#pragma once

#include <ntrailer/compare/params.hpp>
#include <ntrailer/core/error.hpp>
#include <ntrailer/io/metrics.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace ntrailer {

/// Most noise seeds a comparison runs per scenario and controller (--seeds).
inline constexpr int kMaxCompareSeeds = 100000;

struct CompareOptions {
  /// The types to run, in the order of the tables; each at most once, at least one.
  std::vector<ControllerType> controllers{ControllerType::vfo, ControllerType::nmpc,
                                          ControllerType::lqr, ControllerType::pure_pursuit};
  /// K noise seeds per scenario and controller, in [1, kMaxCompareSeeds]; a scenario without any
  /// testbed model has no noise and runs once (K = 1 for it).
  int seeds{1};
  int jobs{1};  ///< threads; 0: all cores
  /// Called after each run, never from two threads at once: runs done, total, seconds since
  /// start (the CLI's progress bar on a terminal).
  std::function<void(long, long, double)> progress;
};

/// One run: scenario x controller x seed (comparison.csv's row): its identity and its figures
/// (metrics.hpp: comparison.csv's metric columns are metric_table's, as runs.csv's).
struct CompareRow : RunMetrics {
  std::string scenario;  ///< the scenario's name
  ControllerType controller{ControllerType::vfo};
  int seed_index{0};      ///< k in [0, K)
  std::uint64_t seed{0};  ///< the noise seed of run k (the scenario's own for k = 0)
  std::string refused;    ///< non-empty: the type refused the scenario (the one-line reason)
  std::vector<double> step_cpu_seconds;  ///< per control step (timing.json only)
};

/// The runs of a comparison, ordered by scenario (as given), controller (as given), seed.
struct CompareResult {
  std::vector<std::string> scenarios;  ///< names, in order
  std::vector<ControllerType> controllers;
  /// What comparison.md states per scenario: the settling time the errors are taken after
  /// ("t >= 35 s", "tracking instants of the path", "none (set-point)").
  std::vector<std::string> settling;
  std::vector<CompareRow> rows;
};

/// Parses --controllers' list ("vfo,nmpc"): Error (invalid_input) naming `key` for an unknown
/// type (with a did-you-mean), an empty list or a type given twice.
std::vector<ControllerType> parse_controller_list(const std::string& text,
                                                  const std::string& key = "--controllers");

/// Runs every scenario (names distinct: Error otherwise) with every controller over the seeds;
/// each run's name is "SCENARIO (TYPE)", e.g. "e4 (nmpc)" (its summary.json `name`, the label
/// of its curves in the overlay figures). `keep_runs`, when set, receives the directory
/// layout's runs to keep: for each scenario x controller that ran, the scenario and result of
/// seed 0 (for the overlay figures).
struct KeptRun {
  std::string scenario;
  ControllerType controller{ControllerType::vfo};
  Scenario run_scenario;
  RunResult result;
};
CompareResult run_comparison(const std::vector<Scenario>& scenarios, const CompareOptions& options,
                             std::vector<KeptRun>* keep_runs = nullptr);

/// comparison.csv's text: a header, one row per run, numbers in their shortest round-trip form.
std::string comparison_csv(const CompareResult& result);
/// comparison.md's text: per scenario a table of each controller's aggregate over its seeds,
/// its success rate beside the failures' reasons and counts.
std::string comparison_markdown(const CompareResult& result);
/// The failures of a scenario x controller's runs as "reason N, reason M" (most frequent first,
/// then in Failure's order); "" when every run succeeded or the type refused.
std::string failure_summary(const std::vector<const CompareRow*>& rows);
/// The console's summary of `ntrailer compare`: one line per scenario x controller with its
/// success rate and failures, or the reason it was refused.
std::string comparison_console_summary(const CompareResult& result);
/// timing.json and timing.md: CPU time per control step p50/p99/max per scenario x controller.
std::string comparison_timing_json(const CompareResult& result);
std::string comparison_timing_markdown(const CompareResult& result);

/// Writes comparison.csv, comparison.md, timing.json, timing.md and, from `kept`, one run
/// directory per scenario x controller under runs/SCENARIO/CONTROLLER into `dir` (created
/// if needed), all in one commit of a DirectoryWriter (io/dir_writer.hpp). SCENARIO is a folder
/// name unique within the comparison (scenarios "a/b" and "a_b": runs/a_b-0 and runs/a_b).
/// Refuses (OutputError, refused) a `dir` that holds an earlier comparison unless `force`, which
/// replaces the earlier comparison's files and folders (runs/, figures/) once the new ones are
/// complete.
void write_comparison(const std::string& dir, const CompareResult& result,
                      const std::vector<KeptRun>& kept, bool force);

class DirectoryWriter;
struct DirectoryWriterOptions;

/// A comparison's writer options: its files and folders owned, replaced when `force`.
DirectoryWriterOptions comparison_writer_options(bool force);

/// What write_comparison writes, staged into `writer` (the CLI then renders the overlay figures
/// into the same staging before one commit).
void stage_comparison(DirectoryWriter& writer, const CompareResult& result,
                      const std::vector<KeptRun>& kept);

/// Checks, before any run, that comparison files can go into `dir`: creates it when missing and
/// refuses (OutputError, refused) a directory that cannot be created or written, or that holds an
/// earlier comparison.csv unless `force`. The message names `key` (the CLI's -o).
void check_comparison_dir(const std::string& dir, bool force, const std::string& key = "-o");

/// Where the overlay figures of `scenario` go: DIR/figures/SCENARIO (SCENARIO as in runs/).
std::string comparison_figure_dir(const std::string& dir, const CompareResult& result,
                                  const std::string& scenario);

/// The run directories write_comparison kept for `scenario`, one per controller that ran, in
/// the comparison's order (what the overlay figures are drawn from).
std::vector<std::string> kept_run_dirs(const std::string& dir, const CompareResult& result,
                                       const std::string& scenario);

}  // namespace ntrailer
