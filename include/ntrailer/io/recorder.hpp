// The log and the summary of a run, kept once for every task, reference kind and ingredient:
// RunRecorder owns the trajectory's columns and the summary's accumulators; run_scenario feeds
// it one row per control instant from whichever loop it runs (perfect sensing or testbed) and
// whichever controller (run_controllers.hpp). The columns and their order are stated once, in
// trajectory_column_info; the record functions append each row's values in that order.
#pragma once

#include <ntrailer/core/simulation.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/run_controllers.hpp>
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/testbed/testbed.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace ntrailer {

/// One column of trajectory.csv: its name, unit and meaning (summary.json's `columns` table).
struct ColumnInfo {
  std::string name;
  /// SI unit ("rad", "m", "rad/s", "m/s", "s"); "1" for a dimensionless number, a 0/1 flag or an
  /// index; "" for a text column (status, mode).
  std::string unit;
  std::string meaning;  ///< one line, citing the paper's equation where there is one
};

/// Every column of trajectory.csv, in the file's order, for N trailers and the ingredients on:
/// the core columns, then the testbed's, the path's, k_g, the NMPC solver's (`solver`: a run of
/// controller.type nmpc), then `status` and, with joint limits, `mode`. Each column is described
/// here once; trajectory_columns and summary.json's `columns` come from it.
std::vector<ColumnInfo> trajectory_column_info(int trailers, bool testbed, bool path,
                                               bool joint_limited, bool solver = false);

/// The numeric columns of a run's trajectory (TrajectoryTable::columns), in order: the names of
/// trajectory_column_info without the text columns `status` and `mode`.
std::vector<std::string> trajectory_columns(int trailers, bool testbed, bool path,
                                            bool joint_limited, bool solver = false);

/// The same for a scenario's run: its trailers, testbed, path, joint limits and controller type,
/// and with the physics plant (plant.model: mujoco) its columns after the other numeric ones.
std::vector<ColumnInfo> trajectory_column_info(const Scenario& scenario);
std::vector<std::string> trajectory_columns(const Scenario& scenario);

class RunRecorder {
 public:
  /// Sizes the table for the scenario's instants and fixes its columns: testbed columns when
  /// any testbed model is on, path columns for a path, k_g (and the mode) with joint limits.
  explicit RunRecorder(const Scenario& scenario);

  /// One instant of the perfect-sensing loop: the controller's own error is the one judged.
  void record(const SimulationSample<double, kDynamic>& x, const RunStep& step);
  /// One instant of the testbed loop: the true error (reference - true posture) is judged;
  /// `twin` is what the same controller commands at the same instant from the true posture, or
  /// null when the scenario turns the feedback-error figures off (summary.feedback_error).
  void record(const TestbedSample<double, kDynamic>& x, const RunStep& step,
              const ControlOutput<double>* twin);

  /// The physics plant's columns of the instant just recorded (plant.model: mujoco).
  void record_plant(const PhysicsState& state);

  /// The table and the summary, with the final state q.
  RunResult finish(const StateVector<double, kDynamic>& q);

 private:
  void record_core(const SimulationSample<double, kDynamic>& x, const Vec3<double>& e);
  void record_ingredients(const SimulationSample<double, kDynamic>& x, const RunStep& step,
                          const Vec3<double>& e);

  const Scenario& sc_;
  int n_;
  bool tracking_, testbed_, path_, limited_, solver_columns_;
  double w_;  // of W in final_error_norm
  Vehicle<double> plant_;
  RunResult result_;
  std::vector<SegmentPose<double>> poses_;
  std::vector<double> norms_;  // ||We|| (set-point) or ||e*|| (tracking) per instant
  std::size_t saturated_{0}, settled_{0}, guarded_{0}, twin_samples_{0};
  double sum_pos2_{0}, sum_theta2_{0}, max_pos_{0};
  int last_sign_{0};
  double last_omega_0_{0}, variation_{0};
  bool has_prev_{false};
  double prev_x_{0}, prev_y_{0};
  // testbed
  double sum_est2_{0}, sum_est_theta2_{0}, max_est_{0}, sum_dw2_{0}, sum_dwc2_{0};
  // path
  PathRunSummary path_summary_;
  double sum_track2_{0}, sum_track_theta2_{0};
  int last_segment_{0};
  double last_error_{0};
  // last reports, for the totals
  std::optional<PathReport> last_path_;
  std::optional<GuardReport<double>> last_guard_;
  // NMPC
  std::optional<SolverRunSummary> solver_;
  double sum_iterations_{0};
  std::size_t solves_{0};
};

}  // namespace ntrailer
