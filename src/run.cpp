#include <ntrailer/run.hpp>

#include <ntrailer/kinematics.hpp>
#include <ntrailer/simulation.hpp>

#include <algorithm>
#include <cmath>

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
  for (const char* s : {"theta_N", "x_N", "y_N", "omega_0", "v_0", "e_theta", "e_x", "e_y",
                        "theta_r", "x_r", "y_r", "omega_Nr", "v_Nr", "omega_N", "v_N", "omega_0c",
                        "v_0c", "omega_R", "omega_L", "k_s", "We_norm", "theta_a"})
    c.emplace_back(s);
  for (int i = 0; i < n; ++i)
    for (const char* s : {"theta_", "x_", "y_"}) c.push_back(s + std::to_string(i));
  return c;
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

  RunResult result;
  TrajectoryTable& tab = result.trajectory;
  tab.columns = trajectory_columns(n);
  const std::size_t rows = std::size_t(sc.simulation.periods()) + 1;
  tab.values.reserve(rows * tab.columns.size());
  tab.status.reserve(rows);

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
  s.settling_time = tracking ? std::optional<double>(sc.summary.settling_time.value_or(
                                   sc.simulation.duration / 2))
                             : std::nullopt;

  std::vector<SegmentPose<double>> poses(n + 1);
  std::vector<double> norms;  // ||We|| (set-point) or ||e*|| (tracking) per instant
  norms.reserve(rows);
  std::size_t saturated = 0, settled = 0;
  double sum_pos2 = 0, sum_theta2 = 0, max_pos = 0;
  int last_sign = 0;

  simulate_closed_loop(plant, controller, reference, sc.simulation, q,
                       [&](const SimulationSample<double, kDynamic>& x) {
    const ControlOutput<double>& c = x.control;
    const ReferenceSample<double>& r = x.reference;
    segment_poses(plant, x.q, poses);
    auto& v = tab.values;
    v.push_back(x.t);
    for (int i = 0; i < n + 3; ++i) v.push_back(x.q[i]);
    for (double d : {c.command[0], c.command[1], c.error[0], c.error[1], c.error[2],
                     r.posture.theta, r.posture.x, r.posture.y, r.unicycle[0], r.unicycle[1],
                     x.last_trailer_velocity[0], x.last_trailer_velocity[1], c.nominal[0],
                     c.nominal[1], c.wheels.right, c.wheels.left, c.scale, c.weighted_error_norm,
                     c.theta_a})
      v.push_back(d);
    for (int i = 0; i < n; ++i) {
      v.push_back(poses[i].posture.theta);
      v.push_back(poses[i].posture.x);
      v.push_back(poses[i].posture.y);
    }
    tab.status.push_back(c.status);

    // summary accumulators
    for (int i = 0; i < n; ++i) s.max_abs_beta[i] = std::max(s.max_abs_beta[i], std::abs(x.q[i]));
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
    norms.push_back(tracking ? pos : c.weighted_error_norm);
    if (tracking && x.t >= *s.settling_time - 1e-9 * sc.simulation.control_period) {
      ++settled;
      sum_pos2 += pos * pos;
      sum_theta2 += c.error[0] * c.error[0];
      max_pos = std::max(max_pos, pos);
    }
    s.final_error = c.error;
    s.final_error_norm = weighted_error_norm(c.error, w);
  });

  s.samples = tab.rows();
  s.saturation_fraction = s.samples ? double(saturated) / double(s.samples) : 0.0;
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
