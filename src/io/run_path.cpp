// Running a path scenario: the closed loop of run_scenario with a PathFollower in place of the
// single controller and reference (perfect sensing, ideal actuators, RK4 as in
// simulate_closed_loop).
#include <ntrailer/io/run.hpp>

#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/path/path_follower.hpp>

#include <algorithm>
#include <cmath>

namespace ntrailer {

RunResult run_path_scenario(const Scenario& sc) {
  const int n = sc.trailer_count();
  const Vehicle<double> plant = sc.vehicle();
  PathFollower follower(sc.controller_model(), sc.path->follower);
  follower.set_plan(sc.path->plan);
  follower.activate();
  StateVector<double, kDynamic> q = sc.initial_state();

  RunResult result;
  TrajectoryTable& tab = result.trajectory;
  tab.columns.push_back("t");
  for (int i = 1; i <= n; ++i) tab.columns.push_back("beta_" + std::to_string(i));
  for (const char* c :
       {"theta_N", "x_N",     "y_N",     "omega_0",  "v_0",     "e_theta", "e_x", "e_y",
        "theta_r", "x_r",     "y_r",     "omega_Nr", "v_Nr",    "omega_N", "v_N", "omega_0c",
        "v_0c",    "omega_R", "omega_L", "k_s",      "We_norm", "theta_a"})
    tab.columns.emplace_back(c);
  for (int i = 0; i < n; ++i)
    for (const char* c : {"theta_", "x_", "y_"}) tab.columns.push_back(c + std::to_string(i));
  for (const char* c : {"segment", "settling", "sigma", "s_r", "tractor_guided"})
    tab.columns.emplace_back(c);
  const long periods = sc.simulation.periods();
  tab.values.reserve(std::size_t(periods + 1) * tab.columns.size());
  tab.status.reserve(std::size_t(periods + 1));

  RunSummary& s = result.summary;
  s.name = sc.name;
  s.task = Task::tracking;
  s.sigma = sc.path->follower.first_sigma;
  s.trailers = n;
  s.duration = sc.simulation.duration;
  s.max_abs_beta.assign(n, 0.0);
  s.folding_angle = sc.summary.folding_angle;
  s.omega_0_max = plant.max_angular_velocity();
  s.v_0_max = plant.max_linear_velocity();
  s.max_wheel_speed = sc.tractor.max_wheel_speed;
  PathRunSummary ps;
  ps.segments = int(sc.path->plan.segments.size());
  ps.length = sc.path->plan.length();
  ps.planned_duration = sc.path->plan.duration();

  const double T_p = sc.simulation.control_period;
  const double h = T_p / double(sc.simulation.substeps);
  Rk4Workspace<double, kDynamic> work(n);
  std::vector<SegmentPose<double>> poses(n + 1);
  std::size_t saturated = 0;
  double sum_pos2 = 0, sum_theta2 = 0;
  int last_sign = 0;
  int last_segment = 0;
  double last_error = 0;
  for (long k = 0; k <= periods; ++k) {
    const double t = double(k) * T_p;
    const Posture<double> q_N{q[n], q[n + 1], q[n + 2]};
    const PathStep step = follower.step(t, q_N, q.head(n));
    const ControlOutput<double>& c = step.control;
    const ReferenceSample<double>& r = step.reference;
    const Velocity<double> u_N = propagate_from_tractor(plant, q.head(n), c.command);
    segment_poses(plant, q, poses);
    const bool settling = step.mode == FollowerMode::settling;

    auto& v = tab.values;
    v.push_back(t);
    for (int i = 0; i < n + 3; ++i) v.push_back(q[i]);
    for (double d :
         {c.command[0], c.command[1], c.error[0], c.error[1], c.error[2], r.posture.theta,
          r.posture.x, r.posture.y, r.unicycle[0], r.unicycle[1], u_N[0], u_N[1], c.nominal[0],
          c.nominal[1], c.wheels.right, c.wheels.left, c.scale, c.weighted_error_norm, c.theta_a})
      v.push_back(d);
    for (int i = 0; i < n; ++i) {
      v.push_back(poses[i].posture.theta);
      v.push_back(poses[i].posture.x);
      v.push_back(poses[i].posture.y);
    }
    v.push_back(double(step.segment));
    v.push_back(settling ? 1.0 : 0.0);
    v.push_back(step.sigma);
    v.push_back(step.distance);
    v.push_back(step.guidance == Guidance::tractor ? 1.0 : 0.0);
    tab.status.push_back(c.status);

    for (int i = 0; i < n; ++i) s.max_abs_beta[i] = std::max(s.max_abs_beta[i], std::abs(q[i]));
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
    const double pos = std::hypot(c.error[1], c.error[2]);
    // A segment's set-point was left (next segment) or reached (the goal): its end error.
    if (step.segment != last_segment) ps.end_errors.push_back(last_error);
    if (step.mode == FollowerMode::goal_reached && !ps.goal_time) ps.end_errors.push_back(pos);
    if (step.mode == FollowerMode::tracking) {
      ++ps.tracking_samples;
      sum_pos2 += pos * pos;
      sum_theta2 += c.error[0] * c.error[0];
      ps.max_tracking_error = std::max(ps.max_tracking_error, pos);
      ps.max_reference_speed = std::max(ps.max_reference_speed, std::abs(r.unicycle[1]));
    }
    ps.max_abs_v_N = std::max(ps.max_abs_v_N, std::abs(u_N[1]));
    if (step.mode == FollowerMode::goal_reached && !ps.goal_time) ps.goal_time = t;
    last_segment = step.segment;
    last_error = pos;
    s.final_error = c.error;
    s.final_error_norm = weighted_error_norm(c.error, sc.controller.w);

    if (k == periods) break;
    for (int i = 0; i < sc.simulation.substeps; ++i) rk4_step(plant, q, c.command, h, work);
  }

  const Progress progress = follower.progress();
  ps.cusps_passed = progress.cusps_passed;
  ps.cusp_timeouts = progress.cusp_timeouts;
  ps.goal_reached = progress.goal_reached;
  if (ps.tracking_samples) {
    ps.rms_tracking_error = std::sqrt(sum_pos2 / double(ps.tracking_samples));
    ps.rms_tracking_orientation_error = std::sqrt(sum_theta2 / double(ps.tracking_samples));
    s.rms_position_error = ps.rms_tracking_error;
    s.rms_orientation_error = ps.rms_tracking_orientation_error;
    s.max_position_error = ps.max_tracking_error;
  }
  s.samples = tab.rows();
  s.saturation_fraction = s.samples ? double(saturated) / double(s.samples) : 0.0;
  for (int i = 0; i < n; ++i)
    if (s.max_abs_beta[i] > s.folding_angle) s.folded_joints.push_back(i + 1);
  s.folded = !s.folded_joints.empty();
  s.converged = ps.goal_reached;
  s.convergence_time = ps.goal_time;
  s.final_state.assign(q.data(), q.data() + q.size());
  s.path = ps;
  return result;
}

}  // namespace ntrailer
