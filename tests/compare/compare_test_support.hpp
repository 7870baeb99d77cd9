// Shared set-up of the comparator tests: the paper's vehicle with n trailers (offsets of either
// sign), the line and circle references, and a closed-loop run that reports the tracking error.
#pragma once

#include <ntrailer/compare/timed_reference.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/simulation.hpp>
#include <ntrailer/core/vehicle.hpp>
#include <ntrailer/core/vfo.hpp>
#include <ntrailer/reference/reference.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace ntrailer::test {

/// E2A's dimensions (L = 0.229 m, |L_h| = 0.048 m, r = 0.0293 m, b = 0.15 m, 6 rad/s) with n
/// trailers; hitch_sign -1 hitches them in front of the axles (forward is then the stable way
/// for a last-trailer law, Eq. 36).
inline Vehicle<double> e2a(int n, double hitch_sign = 1) {
  std::vector<TrailerParams<double>> trailers(std::size_t(n), {0.229, hitch_sign * 0.048});
  return Vehicle<double>(TractorParams<double>{0.0293, 0.15, 6}, trailers);
}

inline LineTrajectory<double> line() {
  LineTrajectory<double> l;
  l.speed = 0.05;
  return l;
}
inline CircleTrajectory<double> circle() {
  CircleTrajectory<double> c;
  c.radius = 0.5;
  c.omega = 0.1;  // 0.05 m/s
  return c;
}

/// What a run showed after its settling time.
struct Tracking {
  double max_position_error{0};  ///< max ||(e_x, e_y)|| over [settle, duration] [m]
  double max_heading_error{0};   ///< max |e_theta| over the same [rad]
  double max_wheel_speed{0};     ///< max(|omega_R|, |omega_L|) over the whole run [rad/s]
  double max_joint_angle{0};     ///< max |beta_i| over the whole run [rad]
  bool all_ok{true};             ///< every status ok (or goal_reached)
};

/// Runs `controller` on `plant` from q0 for `duration` s (T = 0.01 s, 10 RK4 substeps).
template <typename Controller>
Tracking run(const Vehicle<double>& plant, Controller& controller, Eigen::VectorXd q0,
             double duration, double settle) {
  SimulationParams<double> sim;
  sim.duration = duration;
  sim.control_period = 0.01;
  sim.substeps = 10;
  Tracking out;
  const int n = plant.trailer_count();
  simulate_closed_loop(plant, controller, sim, q0, [&](const auto& s, const auto&) {
    const ControlOutput<double>& c = s.control;
    out.all_ok =
        out.all_ok && (c.status == ControlStatus::ok || c.status == ControlStatus::goal_reached);
    out.max_wheel_speed =
        std::max({out.max_wheel_speed, std::abs(c.wheels.right), std::abs(c.wheels.left)});
    out.max_joint_angle = std::max(out.max_joint_angle, s.q.head(n).cwiseAbs().maxCoeff());
    if (s.t >= settle) {
      const Vec3<double> e =
          posture_error(s.reference.posture, Posture<double>{s.q[n], s.q[n + 1], s.q[n + 2]});
      out.max_position_error = std::max(out.max_position_error, std::hypot(e[1], e[2]));
      out.max_heading_error = std::max(out.max_heading_error, std::abs(e[0]));
    }
  });
  return out;
}

/// The start: the reference's posture at t = 0 moved by (dx, dy) [m] and turned by dtheta
/// [rad], straight joints.
inline Eigen::VectorXd offset_start(const TimedReference& ref, int n, double dtheta, double dx,
                                    double dy) {
  const Posture<double> p = ref.sample(0).posture;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n + 3);
  q[n] = p.theta + dtheta;
  q[n + 1] = p.x + dx;
  q[n + 2] = p.y + dy;
  return q;
}

}  // namespace ntrailer::test
