// The numbers a run hands to its writers must all be finite: the first one that is not, by name,
// or an empty string. Shared by the validate/simulate property test and its fuzz target.
#pragma once

#include <ntrailer/io/run.hpp>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace ntrailer::test {

namespace detail {

inline void check_value(const char* name, double v, std::string& bad) {
  if (bad.empty() && !std::isfinite(v)) bad = std::string(name) + " = " + std::to_string(v);
}
inline void check_value(const char* name, const std::optional<double>& v, std::string& bad) {
  if (v) check_value(name, *v, bad);
}
inline void check_value(const char* name, const std::vector<double>& v, std::string& bad) {
  for (std::size_t i = 0; i < v.size(); ++i)
    check_value((std::string(name) + "[" + std::to_string(i) + "]").c_str(), v[i], bad);
}

}  // namespace detail

/// "column@row = value" or "summary.field = value" for the first non-finite number of the run,
/// else "". The summary's Eq. 41 limits (omega_0_max, v_0_max, max_wheel_speed) are +inf by
/// contract when the vehicle has no wheel-speed limit; only NaN and -inf count there.
inline std::string first_non_finite(const RunResult& r) {
  const TrajectoryTable& tt = r.trajectory;
  const std::size_t cols = tt.columns.size();
  for (std::size_t i = 0; i < tt.values.size(); ++i)
    if (!std::isfinite(tt.values[i]))
      return "trajectory." + tt.columns[i % cols] + "@row " + std::to_string(i / cols) + " = " +
             std::to_string(tt.values[i]);
  if (tt.values.size() != tt.rows() * cols) return "trajectory: values do not fill rows x columns";

  const RunSummary& s = r.summary;
  std::string bad;
  using detail::check_value;
  check_value("summary.sigma", s.sigma, bad);
  check_value("summary.duration", s.duration, bad);
  check_value("summary.convergence_time", s.convergence_time, bad);
  check_value("summary.final_error_norm", s.final_error_norm, bad);
  for (int i = 0; i < 3; ++i) check_value("summary.final_error", s.final_error[i], bad);
  check_value("summary.max_abs_beta", s.max_abs_beta, bad);
  check_value("summary.folding_angle", s.folding_angle, bad);
  check_value("summary.max_abs_omega_0", s.max_abs_omega_0, bad);
  check_value("summary.max_abs_v_0", s.max_abs_v_0, bad);
  check_value("summary.max_abs_wheel_speed", s.max_abs_wheel_speed, bad);
  for (const double limit : {s.omega_0_max, s.v_0_max, s.max_wheel_speed})
    if (bad.empty() && !(limit > 0)) bad = "summary: an Eq. 41 limit = " + std::to_string(limit);
  check_value("summary.saturation_fraction", s.saturation_fraction, bad);
  check_value("summary.omega_0_variation", s.omega_0_variation, bad);
  check_value("summary.rms_estimation_position_error", s.rms_estimation_position_error, bad);
  check_value("summary.rms_estimation_orientation_error", s.rms_estimation_orientation_error, bad);
  check_value("summary.max_estimation_position_error", s.max_estimation_position_error, bad);
  check_value("summary.rms_omega_0_feedback_error", s.rms_omega_0_feedback_error, bad);
  check_value("summary.rms_omega_0c_feedback_error", s.rms_omega_0c_feedback_error, bad);
  check_value("summary.settling_time", s.settling_time, bad);
  check_value("summary.rms_position_error", s.rms_position_error, bad);
  check_value("summary.rms_orientation_error", s.rms_orientation_error, bad);
  check_value("summary.max_position_error", s.max_position_error, bad);
  check_value("summary.path_length", s.path_length, bad);
  check_value("summary.max_joint_limit_ratio", s.max_joint_limit_ratio, bad);
  check_value("summary.guard_active_fraction", s.guard_active_fraction, bad);
  check_value("summary.final_state", s.final_state, bad);
  if (s.path) {
    const PathRunSummary& p = *s.path;
    check_value("summary.path.goal_time", p.goal_time, bad);
    check_value("summary.path.length", p.length, bad);
    check_value("summary.path.planned_duration", p.planned_duration, bad);
    check_value("summary.path.max_reference_speed", p.max_reference_speed, bad);
    check_value("summary.path.max_abs_v_N", p.max_abs_v_N, bad);
    check_value("summary.path.rms_tracking_error", p.rms_tracking_error, bad);
    check_value("summary.path.max_tracking_error", p.max_tracking_error, bad);
    check_value("summary.path.rms_tracking_orientation_error", p.rms_tracking_orientation_error,
                bad);
    check_value("summary.path.end_errors", p.end_errors, bad);
  }
  return bad;
}

}  // namespace ntrailer::test
