#include <ntrailer/io/recorder.hpp>

#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/io/metrics.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ntrailer {

std::vector<ColumnInfo> trajectory_column_info(int n, bool testbed, bool path, bool joint_limited,
                                               bool solver) {
  std::vector<ColumnInfo> c;
  const auto add = [&c](std::string name, const char* unit, std::string meaning) {
    c.push_back({std::move(name), unit, std::move(meaning)});
  };
  const auto i_th = [](int i) { return std::to_string(i); };
  add("t", "s", "time of the control instant t_k = k T_p");
  for (int i = 1; i <= n; ++i)
    add("beta_" + i_th(i), "rad", "joint angle " + i_th(i) + " (Eq. 6), continuous");
  add("theta_N", "rad", "last trailer's orientation (guidance point P), continuous");
  add("x_N", "m", "last trailer's position x (guidance point P)");
  add("y_N", "m", "last trailer's position y (guidance point P)");
  add("omega_0", "rad/s", "tractor's angular velocity command after scaling, u_0s (Eq. 40)");
  add("v_0", "m/s", "tractor's linear velocity command after scaling, u_0s (Eq. 40)");
  add("e_theta", "rad", "orientation error (Eq. 16), wrapped onto [-pi, pi)");
  add("e_x", "m", "position error x (Eq. 16)");
  add("e_y", "m", "position error y (Eq. 16)");
  add("theta_r", "rad", "reference orientation, continuous");
  add("x_r", "m", "reference position x");
  add("y_r", "m", "reference position y");
  add("omega_Nr", "rad/s", "reference angular velocity (Eq. 15); 0 for a set-point");
  add("v_Nr", "m/s", "reference linear velocity (Eq. 15); 0 for a set-point");
  add("omega_N", "rad/s", "last trailer's angular velocity under the command (Eq. 11)");
  add("v_N", "m/s", "last trailer's linear velocity under the command (Eq. 11)");
  add("omega_0c", "rad/s", "tractor's angular velocity command before scaling, u_0c (Eq. 20)");
  add("v_0c", "m/s", "tractor's linear velocity command before scaling, u_0c (Eq. 20)");
  add("omega_R", "rad/s", "right wheel speed after scaling (Eq. 37)");
  add("omega_L", "rad/s", "left wheel speed after scaling (Eq. 37)");
  add("k_s", "1", "velocity scaling factor in (0, 1] (Eq. 38)");
  add("We_norm", "m",
      "||W e|| (Eq. 17), w from controller.w (set-point) or summary.w (tracking) [m/rad]");
  add("theta_a", "rad", "VFO auxiliary orientation (Eq. 27)");
  for (int i = 0; i < n; ++i) {
    const std::string seg = i == 0 ? "tractor's (segment 0)" : "trailer " + i_th(i) + "'s";
    add("theta_" + i_th(i), "rad", seg + " orientation, for drawing");
    add("x_" + i_th(i), "m", seg + " position x, for drawing");
    add("y_" + i_th(i), "m", seg + " position y, for drawing");
  }
  if (testbed) {
    add("theta_N_hat", "rad",
        "estimated orientation of the last trailer (estimation.method), outer loop");
    add("x_N_hat", "m", "estimated position x of the last trailer (estimation.method), outer loop");
    add("y_N_hat", "m", "estimated position y of the last trailer (estimation.method), outer loop");
    for (int i = 1; i <= n; ++i)
      add("beta_m_" + i_th(i), "rad", "measured joint angle " + i_th(i) + " (encoder), inner loop");
    add("omega_R_actual", "rad/s", "right wheel's actual speed (drive model)");
    add("omega_L_actual", "rad/s", "left wheel's actual speed (drive model)");
    add("vision", "1", "1 where a camera frame was fused at this instant, else 0");
    add("e_theta_true", "rad", "true orientation error (reference - true posture), wrapped");
    add("e_x_true", "m", "true position error x (reference - true posture)");
    add("e_y_true", "m", "true position error y (reference - true posture)");
  }
  if (path) {
    add("segment", "1", "index of the path segment in use, 0-based");
    add("settling", "1", "1 while holding a cusp's or the goal's set-point, else 0");
    add("sigma", "1", "motion strategy in use: -1 backward, +1 forward (Eq. 27)");
    add("s_r", "m", "reference arc length behind along the path");
    add("tractor_guided", "1", "1 on pulling segments, where the tractor is guided, else 0");
  }
  if (joint_limited) add("k_g", "1", "joint guard's factor in [0, 1] on the command");
  if (solver) {
    std::string codes;
    for (int k = 0; k < kSolverStatusCount; ++k)
      codes += (k ? ", " : "") + std::to_string(k) + " " + to_string(SolverStatus(k));
    add("solver_status", "1", "NMPC solver's outcome at this instant: " + codes);
    add("solver_iterations", "1", "Ipopt iterations of this instant's solve (0 when held)");
  }
  add("status", "",
      "control status: ok, goal_reached (Eq. 43 stop), invalid_input, numerical_failure");
  if (joint_limited) add("mode", "", "joint guard's mode: task, guarded, pull_up or resumed");
  return c;
}

std::vector<std::string> trajectory_columns(int n, bool testbed, bool path, bool joint_limited,
                                            bool solver) {
  std::vector<std::string> names;
  for (ColumnInfo& c : trajectory_column_info(n, testbed, path, joint_limited, solver))
    if (!c.unit.empty()) names.push_back(std::move(c.name));
  return names;
}

// The physics plant's columns (plant.model: mujoco), after every other numeric column.
std::vector<ColumnInfo> plant_column_info(int n) {
  std::vector<ColumnInfo> c{
      {"omega_R_plant", "rad/s", "physics plant: right driven wheel's actual speed"},
      {"omega_L_plant", "rad/s", "physics plant: left driven wheel's actual speed"},
      {"tau_R", "N m", "physics plant: right motor's torque (|tau| <= plant.motor_torque)"},
      {"tau_L", "N m", "physics plant: left motor's torque (|tau| <= plant.motor_torque)"},
      {"slip_R", "m/s", "physics plant: right wheel's slip, r omega_R - its centre's speed"},
      {"slip_L", "m/s", "physics plant: left wheel's slip, r omega_L - its centre's speed"}};
  for (int i = 0; i <= n; ++i)
    c.push_back({"skid_" + std::to_string(i), "m/s",
                 std::string("physics plant: lateral speed of ") +
                     (i == 0 ? "the tractor's" : "trailer " + std::to_string(i) + "'s") +
                     " axle midpoint (0 without side slip, Eq. 10)"});
  return c;
}

std::vector<ColumnInfo> trajectory_column_info(const Scenario& sc) {
  std::vector<ColumnInfo> c =
      trajectory_column_info(sc.trailer_count(), sc.testbed.any_enabled(), bool(sc.path),
                             sc.has_joint_guard(), sc.comparator.type == ControllerType::nmpc);
  if (sc.plant.model == PlantModel::mujoco) {
    const auto text =
        std::find_if(c.begin(), c.end(), [](const ColumnInfo& i) { return i.unit.empty(); });
    const std::vector<ColumnInfo> p = plant_column_info(sc.trailer_count());
    c.insert(text, p.begin(), p.end());
  }
  return c;
}

std::vector<std::string> trajectory_columns(const Scenario& sc) {
  std::vector<std::string> names;
  for (ColumnInfo& c : trajectory_column_info(sc))
    if (!c.unit.empty()) names.push_back(std::move(c.name));
  return names;
}

RunRecorder::RunRecorder(const Scenario& sc)
    : sc_(sc),
      n_(sc.trailer_count()),
      tracking_(sc.controller.vfo.task == Task::tracking),
      testbed_(sc.testbed.any_enabled()),
      path_(bool(sc.path)),
      limited_(sc.has_joint_limits()),
      solver_columns_(sc.comparator.type == ControllerType::nmpc),
      w_(tracking_ && !path_ ? sc.summary.w : sc.controller.w),
      plant_(sc.vehicle()),
      poses_(std::size_t(n_ + 1)) {
  TrajectoryTable& tab = result_.trajectory;
  tab.columns = trajectory_columns(sc);
  const std::size_t rows = std::size_t(sc.simulation.periods()) + 1;
  tab.values.reserve(rows * tab.columns.size());
  tab.status.reserve(rows);
  if (sc.has_joint_guard()) tab.mode.reserve(rows);
  norms_.reserve(rows);

  RunSummary& s = result_.summary;
  s.name = sc.name;
  s.controller = sc.comparator.type;
  s.task = path_ ? Task::tracking : sc.controller.vfo.task;
  s.sigma = path_ ? sc.path->follower.first_sigma : sc.controller.vfo.sigma;
  s.trailers = n_;
  s.duration = sc.simulation.duration;
  s.max_abs_beta.assign(std::size_t(n_), 0.0);
  s.folding_angle = sc.summary.folding_angle;
  s.omega_0_max = plant_.max_angular_velocity();
  s.v_0_max = plant_.max_linear_velocity();
  s.max_wheel_speed = sc.tractor.max_wheel_speed;
  s.joint_limited = limited_;
  s.tolerance = tracking_ && !path_ ? sc.summary.tracking_tolerance : sc.controller.delta;
  s.evaluation_window = evaluation_window(sc);
  if (tracking_ && !path_)
    s.settling_time = sc.summary.settling_time.value_or(sc.simulation.duration / 2);
  if (path_) {
    path_summary_.segments = int(sc.path->plan.segments.size());
    path_summary_.length = sc.path->plan.length();
    path_summary_.planned_duration = sc.path->plan.duration();
  }
}

// The core columns and the accumulators every run has; `e` is the error the summary judges.
void RunRecorder::record_core(const SimulationSample<double, kDynamic>& x, const Vec3<double>& e) {
  const int n = n_;
  const ControlOutput<double>& c = x.control;
  const ReferenceSample<double>& r = x.reference;
  TrajectoryTable& tab = result_.trajectory;
  RunSummary& s = result_.summary;
  segment_poses(plant_, x.q, poses_);
  auto& v = tab.values;
  v.push_back(x.t);
  for (int i = 0; i < n + 3; ++i) v.push_back(x.q[i]);
  for (double d :
       {c.command[0], c.command[1], c.error[0], c.error[1], c.error[2], r.posture.theta,
        r.posture.x, r.posture.y, r.unicycle[0], r.unicycle[1], x.last_trailer_velocity[0],
        x.last_trailer_velocity[1], c.nominal[0], c.nominal[1], c.wheels.right, c.wheels.left,
        c.scale, c.weighted_error_norm, c.theta_a})
    v.push_back(d);
  for (int i = 0; i < n; ++i) {
    v.push_back(poses_[i].posture.theta);
    v.push_back(poses_[i].posture.x);
    v.push_back(poses_[i].posture.y);
  }
  tab.status.push_back(c.status);

  for (int i = 0; i < n; ++i) {
    const double b = std::abs(x.q[i]);
    s.max_abs_beta[i] = std::max(s.max_abs_beta[i], b);
    if (limited_)
      s.max_joint_limit_ratio = std::max(s.max_joint_limit_ratio, b / sc_.trailers[i].joint_limit);
  }
  if (limited_) {
    bool violated = false;
    for (int i = 0; i < n; ++i) violated |= std::abs(x.q[i]) > sc_.trailers[i].joint_limit;
    if (violated) ++s.joint_limit_violations;
  }
  const double xN = x.q[n + 1], yN = x.q[n + 2];
  if (has_prev_) s.path_length += std::hypot(xN - prev_x_, yN - prev_y_);
  has_prev_ = true, prev_x_ = xN, prev_y_ = yN;
  s.max_abs_omega_0 = std::max(s.max_abs_omega_0, std::abs(c.command[0]));
  s.max_abs_v_0 = std::max(s.max_abs_v_0, std::abs(c.command[1]));
  s.max_abs_wheel_speed =
      std::max({s.max_abs_wheel_speed, std::abs(c.wheels.right), std::abs(c.wheels.left)});
  if (c.saturated) ++saturated_;
  ++s.status_counts[int(c.status)];
  if (std::abs(c.command[1]) > kReversalSpeedThreshold) {
    const int sign = c.command[1] > 0 ? 1 : -1;
    if (last_sign_ != 0 && sign != last_sign_) ++s.tractor_reversals;
    last_sign_ = sign;
  }
  s.final_error = e;
  s.final_error_norm = weighted_error_norm(e, w_);
  if (x.k > 0) variation_ += std::abs(c.command[0] - last_omega_0_);
  last_omega_0_ = c.command[0];
}

// The task's accumulators, then the path's and the guard's columns (after any testbed columns).
void RunRecorder::record_ingredients(const SimulationSample<double, kDynamic>& x,
                                     const RunStep& step, const Vec3<double>& e) {
  TrajectoryTable& tab = result_.trajectory;
  const double pos = std::hypot(e[1], e[2]);
  if (step.path) {
    const PathReport& p = *step.path;
    PathRunSummary& ps = path_summary_;
    tab.values.push_back(double(p.segment));
    tab.values.push_back(p.mode == FollowerMode::settling ? 1.0 : 0.0);
    tab.values.push_back(p.sigma);
    tab.values.push_back(p.distance);
    tab.values.push_back(p.guidance == Guidance::tractor ? 1.0 : 0.0);
    // A segment's set-point was left (next segment) or reached (the goal): its end error.
    const bool goal_now = p.mode == FollowerMode::goal_reached && !ps.goal_time;
    if (p.segment != last_segment_) ps.end_errors.push_back(last_error_);
    if (goal_now) ps.end_errors.push_back(pos);
    if (p.mode == FollowerMode::tracking) {
      ++ps.tracking_samples;
      sum_track2_ += pos * pos;
      sum_track_theta2_ += e[0] * e[0];
      ps.max_tracking_error = std::max(ps.max_tracking_error, pos);
      ps.max_reference_speed = std::max(ps.max_reference_speed, std::abs(x.reference.unicycle[1]));
    }
    ps.max_abs_v_N = std::max(ps.max_abs_v_N, std::abs(x.last_trailer_velocity[1]));
    if (goal_now) ps.goal_time = x.t;
    last_segment_ = p.segment;
    last_error_ = pos;
    last_path_ = p;
  } else {
    norms_.push_back(tracking_ ? pos : weighted_error_norm(e, sc_.controller.w));
    const RunSummary& s = result_.summary;
    if (tracking_ && x.t >= *s.settling_time - 1e-9 * sc_.simulation.control_period) {
      ++settled_;
      sum_pos2_ += pos * pos;
      sum_theta2_ += e[0] * e[0];
      max_pos_ = std::max(max_pos_, pos);
    }
  }
  if (step.guard) {
    const GuardReport<double>& g = *step.guard;
    tab.values.push_back(g.factor);
    tab.mode.push_back(g.mode);
    if (g.factor < 1) ++guarded_;
    last_guard_ = g;
  }
  if (step.solver) {
    const SolverReport& r = *step.solver;
    if (!solver_) solver_.emplace();
    ++solver_->status_counts[int(r.status)];
    solver_->max_iterations = std::max(solver_->max_iterations, r.iterations);
    if (r.status != SolverStatus::held) sum_iterations_ += r.iterations, ++solves_;
    if (r.over_budget &&
        (r.status == SolverStatus::fallback_shifted || r.status == SolverStatus::fallback_zero))
      ++solver_->budget_fallbacks;
  }
  if (solver_columns_) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    tab.values.push_back(step.solver ? double(int(step.solver->status)) : nan);
    tab.values.push_back(step.solver ? double(step.solver->iterations) : nan);
  }
}

void RunRecorder::record(const SimulationSample<double, kDynamic>& x, const RunStep& step) {
  record_core(x, x.control.error);
  record_ingredients(x, step, x.control.error);
}

void RunRecorder::record(const TestbedSample<double, kDynamic>& x, const RunStep& step,
                         const ControlOutput<double>* twin) {
  const int n = n_;
  const Posture<double> truth{x.base.q[n], x.base.q[n + 1], x.base.q[n + 2]};
  const Vec3<double> e_true = posture_error(x.base.reference.posture, truth);
  record_core(x.base, e_true);
  auto& v = result_.trajectory.values;
  for (double d : {x.feedback.theta, x.feedback.x, x.feedback.y}) v.push_back(d);
  for (int i = 0; i < n; ++i) v.push_back(x.beta_measured[i]);
  v.push_back(x.wheels_actual.right);
  v.push_back(x.wheels_actual.left);
  v.push_back(x.vision_delivered ? 1.0 : 0.0);
  for (int i = 0; i < 3; ++i) v.push_back(e_true[i]);
  // estimate error: feedback vs the true last-trailer posture
  const double ex = x.feedback.x - x.base.q[n + 1];
  const double ey = x.feedback.y - x.base.q[n + 2];
  const double et = wrap_to_pi(x.feedback.theta - x.base.q[n]);
  const double ep = std::hypot(ex, ey);
  sum_est2_ += ep * ep;
  sum_est_theta2_ += et * et;
  max_est_ = std::max(max_est_, ep);
  if (twin) {
    const double dw = x.base.control.command[0] - twin->command[0];
    const double dwc = x.base.control.nominal[0] - twin->nominal[0];
    sum_dw2_ += dw * dw;
    sum_dwc2_ += dwc * dwc;
    ++twin_samples_;
  }
  record_ingredients(x.base, step, e_true);
}

void RunRecorder::record_plant(const PhysicsState& p) {
  auto& v = result_.trajectory.values;
  for (double d :
       {p.wheels.right, p.wheels.left, p.torques.right, p.torques.left, p.slip.right, p.slip.left})
    v.push_back(d);
  for (double d : p.skid) v.push_back(d);
}

RunResult RunRecorder::finish(const StateVector<double, kDynamic>& q) {
  TrajectoryTable& tab = result_.trajectory;
  RunSummary& s = result_.summary;
  if (last_guard_) {
    s.pull_ups = last_guard_->pull_ups;
    s.pull_up_timeouts = last_guard_->timeouts;
  }
  s.samples = tab.rows();
  s.omega_0_variation = s.duration > 0 ? variation_ / s.duration : 0.0;
  if (testbed_ && s.samples > 0) {
    const double samples = double(s.samples);
    // A sum of squares past the double range (e.g. L_h = 1e-300 makes omega_0c ~ 1e300) has no
    // finite RMS: left absent rather than written as inf.
    if (twin_samples_ > 0) {
      const double twins = double(twin_samples_);
      const double dw = std::sqrt(sum_dw2_ / twins), dwc = std::sqrt(sum_dwc2_ / twins);
      if (std::isfinite(dw)) s.rms_omega_0_feedback_error = dw;
      if (std::isfinite(dwc)) s.rms_omega_0c_feedback_error = dwc;
    }
    s.rms_estimation_position_error = std::sqrt(sum_est2_ / samples);
    s.rms_estimation_orientation_error = std::sqrt(sum_est_theta2_ / samples);
    s.max_estimation_position_error = max_est_;
  }
  s.saturation_fraction = s.samples ? double(saturated_) / double(s.samples) : 0.0;
  s.guard_active_fraction = s.samples ? double(guarded_) / double(s.samples) : 0.0;
  for (int i = 0; i < n_; ++i)
    if (s.max_abs_beta[i] > s.folding_angle) s.folded_joints.push_back(i + 1);
  s.folded = !s.folded_joints.empty();

  if (path_) {
    PathRunSummary& ps = path_summary_;
    if (last_path_) {
      ps.cusps_passed = last_path_->cusps_passed;
      ps.cusp_timeouts = last_path_->cusp_timeouts;
      ps.goal_reached = last_path_->goal_reached;
    }
    if (ps.tracking_samples) {
      ps.rms_tracking_error = std::sqrt(sum_track2_ / double(ps.tracking_samples));
      ps.rms_tracking_orientation_error =
          std::sqrt(sum_track_theta2_ / double(ps.tracking_samples));
      s.rms_position_error = ps.rms_tracking_error;
      s.rms_orientation_error = ps.rms_tracking_orientation_error;
      s.max_position_error = ps.max_tracking_error;
    }
    s.converged = ps.goal_reached;
    s.convergence_time = ps.goal_time;
    s.path = ps;
    // Judged against the goal itself, whatever the controller reports of it.
    if (!sc_.path->plan.segments.empty()) {
      const int n = n_;
      const Posture<double> end{q[n], q[n + 1], q[n + 2]};
      s.goal_error_norm = weighted_error_norm(
          posture_error(sc_.path->plan.segments.back().end, end), sc_.controller.w);
    }
  } else {
    // Convergence: the first instant from which the error stays within the bound to the end.
    const double bound = tracking_ ? sc_.summary.tracking_tolerance : sc_.controller.delta;
    std::size_t first = norms_.size();
    while (first > 0 && norms_[first - 1] <= bound) --first;
    s.converged = first < norms_.size();
    if (s.converged) s.convergence_time = double(first) * sc_.simulation.control_period;
    if (tracking_ && s.evaluation_window) {
      // The window's instants: t_k >= duration - window, k = 0 .. periods.
      const double start = s.duration - *s.evaluation_window;
      const double tp = sc_.simulation.control_period;
      double worst = 0;
      std::size_t in_window = 0;
      for (std::size_t k = norms_.size(); k-- > 0 && double(k) * tp >= start - 1e-9 * tp;) {
        worst = std::max(worst, norms_[k]);
        ++in_window;
        if (std::isnan(norms_[k])) worst = norms_[k];
      }
      if (in_window > 0) s.window_max_position_error = worst;
    }
    if (tracking_ && settled_ > 0) {
      s.rms_position_error = std::sqrt(sum_pos2_ / double(settled_));
      s.rms_orientation_error = std::sqrt(sum_theta2_ / double(settled_));
      s.max_position_error = max_pos_;
    }
  }
  if (solver_) {
    if (solves_) solver_->mean_iterations = sum_iterations_ / double(solves_);
    s.solver = solver_;
  }
  s.final_state.assign(q.data(), q.data() + q.size());
  return std::move(result_);
}

}  // namespace ntrailer
