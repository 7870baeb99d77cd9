#include <ntrailer/io/run.hpp>

#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/simulation.hpp>
#include <ntrailer/testbed/testbed.hpp>

#include <algorithm>
#include <cmath>
#include <optional>

namespace ntrailer {

int TrajectoryTable::column(const std::string& name) const noexcept {
  const auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? -1 : int(it - columns.begin());
}

std::vector<double> TrajectoryTable::column_values(const std::string& name) const {
  const int c = column(name);
  std::vector<double> v;
  if (c < 0) return v;
  v.reserve(rows());
  for (std::size_t r = 0; r < rows(); ++r) v.push_back(at(r, c));
  return v;
}

namespace {

std::vector<std::string> trajectory_columns(int n) {
  std::vector<std::string> c{"t"};
  for (int i = 1; i <= n; ++i) c.push_back("beta_" + std::to_string(i));
  for (const char* s :
       {"theta_N", "x_N",     "y_N",     "omega_0",  "v_0",     "e_theta", "e_x", "e_y",
        "theta_r", "x_r",     "y_r",     "omega_Nr", "v_Nr",    "omega_N", "v_N", "omega_0c",
        "v_0c",    "omega_R", "omega_L", "k_s",      "We_norm", "theta_a"})
    c.emplace_back(s);
  for (int i = 0; i < n; ++i)
    for (const char* s : {"theta_", "x_", "y_"}) c.push_back(s + std::to_string(i));
  return c;
}

// Columns the testbed adds after the core's, when any of its models is on.
void append_testbed_columns(std::vector<std::string>& c, int n) {
  for (const char* s : {"theta_N_hat", "x_N_hat", "y_N_hat"}) c.emplace_back(s);
  for (int i = 1; i <= n; ++i) c.push_back("beta_m_" + std::to_string(i));
  for (const char* s :
       {"omega_R_actual", "omega_L_actual", "vision", "e_theta_true", "e_x_true", "e_y_true"})
    c.emplace_back(s);
}

}  // namespace

RunResult run_scenario(const Scenario& sc) {
  if (sc.path) return run_path_scenario(sc);
  const int n = sc.trailer_count();
  const Vehicle<double> plant = sc.vehicle();
  CascadedVfoController<double> controller(sc.controller_model(), sc.controller);
  ReferenceSampler<double> reference(sc.reference, sc.controller.vfo.sigma);
  StateVector<double, kDynamic> q = sc.initial_state();
  const bool tracking = sc.controller.vfo.task == Task::tracking;
  const double w = tracking ? sc.summary.w : sc.controller.w;
  const bool limited = sc.has_joint_limits();

  RunResult result;
  TrajectoryTable& tab = result.trajectory;
  tab.columns = trajectory_columns(n);
  const bool testbed = sc.testbed.any_enabled();
  if (testbed) append_testbed_columns(tab.columns, n);
  if (limited) tab.columns.emplace_back("k_g");
  const std::size_t rows = std::size_t(sc.simulation.periods()) + 1;
  tab.values.reserve(rows * tab.columns.size());
  tab.status.reserve(rows);
  if (limited) tab.mode.reserve(rows);

  RunSummary& s = result.summary;
  s.name = sc.name;
  s.task = sc.controller.vfo.task;
  s.sigma = sc.controller.vfo.sigma;
  s.trailers = n;
  s.duration = sc.simulation.duration;
  s.max_abs_beta.assign(n, 0.0);
  s.folding_angle = sc.summary.folding_angle;
  s.omega_0_max = plant.max_angular_velocity();
  s.v_0_max = plant.max_linear_velocity();
  s.max_wheel_speed = sc.tractor.max_wheel_speed;
  s.joint_limited = limited;
  s.settling_time =
      tracking
          ? std::optional<double>(sc.summary.settling_time.value_or(sc.simulation.duration / 2))
          : std::nullopt;

  std::vector<SegmentPose<double>> poses(n + 1);
  std::vector<double> norms;  // ||We|| (set-point) or ||e*|| (tracking) per instant
  norms.reserve(rows);
  std::size_t saturated = 0, settled = 0;
  double sum_pos2 = 0, sum_theta2 = 0, max_pos = 0;
  int last_sign = 0;
  double last_omega_0 = 0, variation = 0;
  double sum_est2 = 0, sum_est_theta2 = 0, max_est = 0;
  std::size_t guarded = 0;
  bool has_prev = false;
  double prev_x = 0, prev_y = 0;

  // `e` is the error the summary judges: the controller's own with perfect sensing, the true one
  // (reference - true posture) on the testbed, where the controller sees an estimate.
  auto record = [&](const SimulationSample<double, kDynamic>& x, const Vec3<double>& e) {
    const ControlOutput<double>& c = x.control;
    const ReferenceSample<double>& r = x.reference;
    segment_poses(plant, x.q, poses);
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
      v.push_back(poses[i].posture.theta);
      v.push_back(poses[i].posture.x);
      v.push_back(poses[i].posture.y);
    }
    tab.status.push_back(c.status);

    // summary accumulators
    for (int i = 0; i < n; ++i) {
      const double b = std::abs(x.q[i]);
      s.max_abs_beta[i] = std::max(s.max_abs_beta[i], b);
      if (limited) {
        s.max_joint_limit_ratio = std::max(s.max_joint_limit_ratio, b / sc.trailers[i].joint_limit);
      }
    }
    if (limited) {
      bool violated = false;
      for (int i = 0; i < n; ++i) violated |= std::abs(x.q[i]) > sc.trailers[i].joint_limit;
      if (violated) ++s.joint_limit_violations;
    }
    const double xN = x.q[n + 1], yN = x.q[n + 2];
    if (has_prev) s.path_length += std::hypot(xN - prev_x, yN - prev_y);
    has_prev = true, prev_x = xN, prev_y = yN;
    s.max_abs_omega_0 = std::max(s.max_abs_omega_0, std::abs(c.command[0]));
    s.max_abs_v_0 = std::max(s.max_abs_v_0, std::abs(c.command[1]));
    s.max_abs_wheel_speed =
        std::max({s.max_abs_wheel_speed, std::abs(c.wheels.right), std::abs(c.wheels.left)});
    if (c.saturated) ++saturated;
    ++s.status_counts[int(c.status)];
    if (std::abs(c.command[1]) > kReversalSpeedThreshold) {
      const int sign = c.command[1] > 0 ? 1 : -1;
      if (last_sign != 0 && sign != last_sign) ++s.tractor_reversals;
      last_sign = sign;
    }
    const double pos = std::hypot(e[1], e[2]);
    norms.push_back(tracking ? pos : weighted_error_norm(e, sc.controller.w));
    if (tracking && x.t >= *s.settling_time - 1e-9 * sc.simulation.control_period) {
      ++settled;
      sum_pos2 += pos * pos;
      sum_theta2 += e[0] * e[0];
      max_pos = std::max(max_pos, pos);
    }
    s.final_error = e;
    s.final_error_norm = weighted_error_norm(e, w);
    if (x.k > 0) variation += std::abs(c.command[0] - last_omega_0);
    last_omega_0 = c.command[0];
  };
  // With joint limits the run uses the guarded controller, and logs its k_g and mode.
  std::optional<JointLimitedController<double>> guarded_controller;
  if (limited) {
    guarded_controller.emplace(sc.controller_model(), sc.controller, sc.joint_guard);
    guarded_controller->set_reference_preview(reference);
  }
  auto record_guard = [&] {
    if (!guarded_controller) return;
    const GuardReport<double>& g = guarded_controller->report();
    tab.values.push_back(g.factor);
    tab.mode.push_back(g.mode);
    if (g.factor < 1) ++guarded;
  };
  auto run_closed_loop = [&](auto& ctrl) {
    simulate_closed_loop(plant, ctrl, reference, sc.simulation, q,
                         [&](const SimulationSample<double, kDynamic>& x) {
                           record(x, x.control.error);
                           record_guard();
                         });
  };
  if (!testbed) {
    if (guarded_controller)
      run_closed_loop(*guarded_controller);
    else
      run_closed_loop(controller);
  } else {
    // The twin: the same controller fed the true posture (and the same measured joints) at the
    // same state, so that omega_0 - omega_0(twin) is the part of the command caused by the
    // feedback error (estimation, camera noise). With joint limits both are guarded.
    double sum_dw2 = 0, sum_dwc2 = 0;
    auto run_testbed = [&](auto& ctrl, auto& twin) {
      simulate_testbed(plant, ctrl, reference, sc.simulation, sc.testbed, q,
                       [&](const TestbedSample<double, kDynamic>& x) {
                         const Posture<double> truth{x.base.q[n], x.base.q[n + 1], x.base.q[n + 2]};
                         const Vec3<double> e_true = posture_error(x.base.reference.posture, truth);
                         record(x.base, e_true);
                         auto& v = tab.values;
                         for (double d : {x.feedback.theta, x.feedback.x, x.feedback.y})
                           v.push_back(d);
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
                         sum_est2 += ep * ep;
                         sum_est_theta2 += et * et;
                         max_est = std::max(max_est, ep);
                         const ControlOutput<double> t =
                             twin.step(x.base.reference, truth, x.beta_measured);
                         const double dw = x.base.control.command[0] - t.command[0];
                         const double dwc = x.base.control.nominal[0] - t.nominal[0];
                         sum_dw2 += dw * dw;
                         sum_dwc2 += dwc * dwc;
                         record_guard();
                       });
    };
    if (guarded_controller) {
      JointLimitedController<double> twin(sc.controller_model(), sc.controller, sc.joint_guard);
      twin.set_reference_preview(reference);
      run_testbed(*guarded_controller, twin);
    } else {
      CascadedVfoController<double> twin(sc.controller_model(), sc.controller);
      run_testbed(controller, twin);
    }
    const double samples = double(std::max<std::size_t>(1, tab.rows()));
    s.rms_omega_0_feedback_error = std::sqrt(sum_dw2 / samples);
    s.rms_omega_0c_feedback_error = std::sqrt(sum_dwc2 / samples);
  }

  if (guarded_controller) {
    s.pull_ups = guarded_controller->report().pull_ups;
    s.pull_up_timeouts = guarded_controller->report().timeouts;
  }
  s.samples = tab.rows();
  s.omega_0_variation = s.duration > 0 ? variation / s.duration : 0.0;
  if (testbed && s.samples > 0) {
    s.rms_estimation_position_error = std::sqrt(sum_est2 / double(s.samples));
    s.rms_estimation_orientation_error = std::sqrt(sum_est_theta2 / double(s.samples));
    s.max_estimation_position_error = max_est;
  }
  s.saturation_fraction = s.samples ? double(saturated) / double(s.samples) : 0.0;
  s.guard_active_fraction = s.samples ? double(guarded) / double(s.samples) : 0.0;
  for (int i = 0; i < n; ++i)
    if (s.max_abs_beta[i] > s.folding_angle) s.folded_joints.push_back(i + 1);
  s.folded = !s.folded_joints.empty();

  // Convergence: the first instant from which the error stays within the bound to the end.
  const double bound = tracking ? sc.summary.tracking_tolerance : sc.controller.delta;
  std::size_t first = norms.size();
  while (first > 0 && norms[first - 1] <= bound) --first;
  s.converged = first < norms.size();
  if (s.converged) s.convergence_time = double(first) * sc.simulation.control_period;
  if (tracking && settled > 0) {
    s.rms_position_error = std::sqrt(sum_pos2 / double(settled));
    s.rms_orientation_error = std::sqrt(sum_theta2 / double(settled));
    s.max_position_error = max_pos;
  }
  s.final_state.assign(q.data(), q.data() + q.size());
  return result;
}

}  // namespace ntrailer
