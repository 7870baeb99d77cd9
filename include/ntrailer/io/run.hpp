// Running a scenario: the closed loop in double precision, its log as a table of named columns
// (what trajectory.csv holds) and its summary (what summary.json holds).
#pragma once

#include <ntrailer/core/status.hpp>
#include <ntrailer/guard/joint_guard.hpp>
#include <ntrailer/io/scenario.hpp>

#include <optional>
#include <string>
#include <vector>

namespace ntrailer {

/// The log of a run: one row per control instant, columns by name, row-major values. The
/// columns and their order are stated once, by trajectory_column_info (recorder.hpp), which
/// also gives each its unit and meaning; `status` (a ControlStatus) and, with the joint guard,
/// `mode` (a GuardMode) are kept apart since they are not numbers.
struct TrajectoryTable {
  std::vector<std::string> columns;
  std::vector<double> values;  ///< rows() x columns.size(), row-major
  std::vector<ControlStatus> status;
  std::vector<GuardMode> mode;  ///< empty without joint limits

  std::size_t rows() const noexcept { return status.size(); }
  /// Index of a column, or -1.
  int column(const std::string& name) const noexcept;
  double at(std::size_t row, int col) const noexcept { return values[row * columns.size() + col]; }
  /// A whole column, copied.
  std::vector<double> column_values(const std::string& name) const;
};

/// What a path run adds to its summary (controller.task: path).
struct PathRunSummary {
  int segments{0};
  int cusps_passed{0};
  int cusp_timeouts{0};  ///< cusps left after settle_timeout without reaching delta
  bool goal_reached{false};
  std::optional<double> goal_time;           ///< [s]
  double length{0};                          ///< of the path [m]
  double planned_duration{0};                ///< sum of the segments' durations, no settling [s]
  double max_reference_speed{0};             ///< max |v_Nr| [m/s]
  double max_abs_v_N{0};                     ///< max |v_N| of the last trailer [m/s]
  std::size_t tracking_samples{0};           ///< instants in the tracking mode
  double rms_tracking_error{0};              ///< RMS ||e*|| over the tracking instants [m]
  double max_tracking_error{0};              ///< max ||e*|| over the tracking instants [m]
  double rms_tracking_orientation_error{0};  ///< RMS e_theta over the tracking instants [rad]
  std::vector<double> end_errors;            ///< ||e*|| when each segment's set-point was left [m]
};

/// What an NMPC run adds to its summary (controller.type nmpc): its instants per SolverStatus
/// and the iterations of its solves.
struct SolverRunSummary {
  std::size_t status_counts[kSolverStatusCount]{};  ///< indexed by SolverStatus
  int max_iterations{0};                            ///< over the instants
  double mean_iterations{0};                        ///< over the instants that solved
  /// Fallback instants whose solve stopped at the CPU budget (SolverReport::over_budget).
  std::size_t budget_fallbacks{0};
  /// Instants whose solve failed and fell back (fallback_shifted, fallback_zero).
  std::size_t failures() const noexcept {
    return status_counts[int(SolverStatus::fallback_shifted)] +
           status_counts[int(SolverStatus::fallback_zero)];
  }
  /// Instants that tried a solve: every instant but the held ones.
  std::size_t solve_instants() const noexcept {
    std::size_t n = 0;
    for (int k = 0; k < kSolverStatusCount; ++k)
      if (SolverStatus(k) != SolverStatus::held) n += status_counts[k];
    return n;
  }
  /// Whether every instant that tried a solve fell back (and some did): the run never applied a
  /// plan of its own.
  bool all_fell_back() const noexcept {
    return solve_instants() > 0 && failures() == solve_instants();
  }
  /// The reason such a run fails: "budget_exceeded" when every fallback stopped at the CPU
  /// budget, else "solver_failure"; nullptr when some solve succeeded.
  const char* failure() const noexcept {
    if (!all_fell_back()) return nullptr;
    return budget_fallbacks == failures() ? "budget_exceeded" : "solver_failure";
  }
};

/// What a user asks first about a run (summary.json). Definitions in the README.
struct RunSummary {
  std::string name;
  ControllerType controller{ControllerType::vfo};  ///< controller.type
  Task task{Task::set_point};
  double sigma{-1};
  int trailers{0};
  std::size_t samples{0};
  double duration{0};
  bool converged{false};
  std::optional<double> convergence_time;  ///< [s]
  double final_error_norm{0};              ///< ||W e|| at the end
  Vec3<double> final_error{Vec3<double>::Zero()};
  std::vector<double> max_abs_beta;  ///< per joint [rad]
  double folding_angle{0};
  bool folded{false};
  std::vector<int> folded_joints;  ///< 1-based
  double max_abs_omega_0{0}, max_abs_v_0{0}, max_abs_wheel_speed{0};
  double omega_0_max{0}, v_0_max{0}, max_wheel_speed{0};  ///< Eq. 41 (+inf without a limit)
  double saturation_fraction{0};
  int tractor_reversals{0};
  /// Total variation of omega_0 per second, sum_k |omega_0(t_k) - omega_0(t_(k-1))| / duration
  /// [rad/s^2]: how much the tractor's turning command oscillates.
  double omega_0_variation{0};
  /// Testbed only: RMS and max of the outer loop's feedback error (estimate - truth) over all
  /// instants: position [m], orientation [rad].
  std::optional<double> rms_estimation_position_error, rms_estimation_orientation_error,
      max_estimation_position_error;
  /// Testbed only: RMS over all instants of omega_0 - omega_0', where omega_0' is what the same
  /// controller (own theta_a memory) commands at the same state from the true posture: the part
  /// of the turning command caused by the feedback error [rad/s]; after scaling (what reaches
  /// the wheels) and before it (u_0c, Eq. 20: shows the amplification of Eq. 9 unclipped).
  std::optional<double> rms_omega_0_feedback_error, rms_omega_0c_feedback_error;
  // tracking only
  std::optional<double> settling_time;
  std::optional<double> rms_position_error, rms_orientation_error, max_position_error;
  /// Tracking only: the evaluation window's length (metrics.hpp, evaluation_window) [s] and the
  /// largest position error ||e*|| over its instants, t >= duration - window [m].
  std::optional<double> evaluation_window, window_max_position_error;
  /// Path only: ||W e|| of the last trailer against the path's goal at the last instant.
  std::optional<double> goal_error_norm;
  /// What the task is judged against: delta (set-point, path) or summary.tracking_tolerance
  /// (tracking) [m].
  double tolerance{0};
  double path_length{0};  ///< length of the guidance point's path [m]
  // joint limits (when the vehicle has them)
  bool joint_limited{false};
  std::size_t joint_limit_violations{0};  ///< instants with some |beta_i| > beta_i,max
  double max_joint_limit_ratio{0};        ///< max over time and joints of |beta_i| / beta_i,max
  double guard_active_fraction{0};        ///< share of instants with k_g < 1
  int pull_ups{0}, pull_up_timeouts{0};
  // instants per status
  std::size_t status_counts[4]{0, 0, 0, 0};
  std::vector<double> final_state;         ///< q at the end
  std::optional<PathRunSummary> path;      ///< path runs only
  std::optional<SolverRunSummary> solver;  ///< controller.type nmpc only
};

/// A whole run.
struct RunResult {
  TrajectoryTable trajectory;
  RunSummary summary;
};

/// Minimum |v_0| [m/s] for an instant to count in tractor_reversals.
inline constexpr double kReversalSpeedThreshold = 1e-4;

/// Runs a scenario in closed loop, one loop for every task and reference kind: the scenario's
/// controller (run_controllers.hpp: the cascade and its reference, or the path follower; inside
/// the joint guard when the vehicle has joint limits) driven by simulate_closed_loop with
/// perfect sensing and ideal actuators, or by simulate_testbed (testbed.hpp) when the scenario
/// turns testbed models on; RunRecorder (recorder.hpp) keeps the log and the summary. On the
/// testbed e_* and We_norm are what the controller saw; the summary's convergence, final and
/// path errors use the true error, except that a path's `converged` is the follower's goal_reached
/// (Eq. 43 on what it saw). Throws ScenarioError for a path with joint limits and
/// controller.joint_guard.recovery (check_path_guard).
///
/// `step_cpu_seconds`, when given, receives the CPU time of this thread spent in each control
/// step of the controller (CLOCK_THREAD_CPUTIME_ID read around step(), the twin's excluded), one
/// entry per instant [s]: what `ntrailer compare` reports in timing.json.
RunResult run_scenario(const Scenario& scenario, std::vector<double>* step_cpu_seconds = nullptr);

}  // namespace ntrailer
