// The figures of a run, described once: the metrics table (name, unit, meaning, which runs it
// applies to, how it is computed from the run's summary) and the one success rule per task kind.
// Every table of results is produced from it: summary.json's `metrics`, runs.csv's metric
// columns (written and read back by name), aggregate.json, comparison.csv and comparison.md,
// and Python's dicts. It sits beside the recorder's column table (recorder.hpp), which
// describes trajectory.csv the same way.
#pragma once

#include <ntrailer/io/run.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace ntrailer {

/// The task kind a run is judged as: a set-point (controller.task set_point), a trajectory
/// (tracking) or a waypoint path (controller.task path).
enum class RunKind : unsigned char { set_point, tracking, path };
const char* to_string(RunKind kind) noexcept;
RunKind run_kind(const RunSummary& summary) noexcept;

/// Why a run is not a success: the first reason that applies, in this order (`none`: a
/// success). The safety events come first, then the controller's own faults, then the task's
/// outcome (one of the last three, by the run's kind).
enum class Failure : unsigned char {
  none,
  folded,           ///< some joint beyond summary.folding_angle
  limit_violated,   ///< some instant with |beta_i| above its joint limit
  solver_failure,   ///< a failed step: status invalid_input or numerical_failure, or an NMPC
                    ///< solve that failed and fell back (fallback_shifted, fallback_zero)
  budget_exceeded,  ///< an NMPC solve stopped at its CPU-time budget (controller.nmpc.max_cpu_time)
  goal_not_reached,  ///< path: not at the goal within delta at the end
  not_converged,     ///< set-point: not parked within delta to the end
  tracking_error,    ///< tracking: the position error over the evaluation window above tolerance
};
inline constexpr int kFailureCount = 8;
/// The name comparison.csv and runs.csv write ("" for none).
const char* to_string(Failure failure) noexcept;
/// The failure of that name ("" is none); nullopt for an unknown name.
std::optional<Failure> parse_failure(const std::string& name) noexcept;

/// The one success rule (docs/outputs.md, "Success"): for every run no fold, no joint-limit
/// violation, no failed step and no exceeded budget; then a set-point parked within delta and
/// staying there to the end (`converged`), a trajectory whose largest position error over the
/// evaluation window (the reference's last full period, or summary.evaluation_window) is within
/// summary.tracking_tolerance, a path whose last trailer is within delta of the goal at the end
/// (||W e|| against the goal, whatever the controller reports).
Failure failure_of(const RunSummary& summary) noexcept;
inline bool succeeded(const RunSummary& summary) noexcept {
  return failure_of(summary) == Failure::none;
}
/// The rule in one line (aggregate.json's "success", comparison.md's legend).
const char* success_rule() noexcept;

/// Instants whose control step failed: status invalid_input or numerical_failure.
std::size_t failed_steps(const RunSummary& summary) noexcept;

/// Every figure of a run that the tables of results carry, one member per row of the metrics
/// table (metric_table), in its order. SweepRow and CompareRow are made of it.
struct RunMetrics {
  bool success{false};
  Failure failure{Failure::none};
  bool converged{false};
  std::optional<double> convergence_time;
  double final_error_norm{0}, final_e_theta{0}, final_e_x{0}, final_e_y{0};
  double max_abs_beta{0};
  bool folded{false};
  double saturation_fraction{0}, max_abs_omega_0{0}, omega_0_variation{0};
  long tractor_reversals{0};
  long failed_steps{0};
  std::optional<double> rms_position_error;
  std::optional<double> rms_estimation_position_error, rms_estimation_orientation_error;
  std::optional<double> rms_omega_0_feedback_error, rms_omega_0c_feedback_error;
  std::optional<double> max_position_error;
  std::optional<double> window_max_position_error;
  std::optional<double> goal_error_norm;
  long joint_limit_violations{0};
  long solver_failures{0};
};

/// One row of the metrics table: a figure of a run.
struct MetricInfo {
  const char* name;
  /// SI unit as trajectory.csv's columns give it; "1" for a count, a 0/1 flag or a ratio; ""
  /// for a text figure (failure).
  const char* unit;
  const char* meaning;  ///< one line
  const char* applies;  ///< the runs that have it (else the cell is empty, JSON null)
  /// The member of RunMetrics that holds it (its type says how a cell is written and read).
  std::variant<bool RunMetrics::*, long RunMetrics::*, double RunMetrics::*,
               std::optional<double> RunMetrics::*, Failure RunMetrics::*>
      member;
  /// How it is computed from the run's summary.
  void (*compute)(const RunSummary&, RunMetrics&);
};

/// Every figure, in the order of runs.csv's and comparison.csv's metric columns.
const std::vector<MetricInfo>& metric_table();

/// The figures of a run: each row's compute, in order.
RunMetrics run_metrics(const RunSummary& summary);

/// A figure as a CSV cell: a flag 0/1, a count as an integer, a number in its shortest
/// round-trip form, an absent number empty, a failure its name.
std::string metric_cell(const MetricInfo& metric, const RunMetrics& metrics);
/// The inverse of metric_cell (metric_cell(m, read) gives `cell` again). Throws Error
/// (invalid_input) "<metric>: <rule> (got '<cell>')" for a cell it cannot be.
void read_metric_cell(const MetricInfo& metric, const std::string& cell, RunMetrics& metrics);
/// A figure as a number (flags 0/1, counts exactly; nullopt when absent or a failure).
std::optional<double> metric_number(const MetricInfo& metric, const RunMetrics& metrics);
/// A figure as JSON text: true/false, an integer, a number, null, or the failure's name
/// (null for none).
std::string metric_json(const MetricInfo& metric, const RunMetrics& metrics);

/// The names of the metric columns, in order.
std::vector<std::string> metric_names();

/// Reads a row of a table written with these metric columns by name: `cells` indexed like
/// `header`; a metric column missing from the header is an Error naming it.
RunMetrics read_metric_cells(const std::vector<std::string>& header,
                             const std::vector<std::string>& cells);

/// A tracking run's evaluation window (summary.json's `evaluation_window`): its length [s],
/// from summary.evaluation_window, else the reference's period (ellipse and circle 2 pi /
/// |omega|, a Lissajous curve with commensurate rates 2 pi p / |w_x| for w_x / w_y = p / q,
/// q <= 1000) when it fits after the settling time, else the run after the settling time.
/// nullopt for a set-point or a path.
std::optional<double> evaluation_window(const Scenario& scenario);
/// The reference's period [s] (see evaluation_window), nullopt when it has none.
std::optional<double> reference_period(const Scenario& scenario);

}  // namespace ntrailer
