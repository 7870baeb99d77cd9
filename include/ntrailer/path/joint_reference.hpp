// The joint angles that make the last trailer follow a reference: beta_r(t) solves the joint
// dynamics beta_i' = omega_(i-1) - omega_i under the last trailer's velocity u_Nr(t), where
// u_(i-1) = J_i^-1(beta_i) u_i (Eq. 9, 12). The path follower's tractor guidance and the LQR
// comparator both integrate it, each in the direction where it is stable: backward in time from
// the end of a pulled segment (sigma L_hi > 0), forward from the start of a pushed one.
// Allocates (construction-time code), not for the control step.
#pragma once

#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/vehicle.hpp>

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <vector>

namespace ntrailer {

/// Eq. 9, 12: beta_i' = omega_(i-1) - omega_i when the last trailer moves with u_N (dim N).
inline Eigen::VectorXd joint_rates(const Vehicle<double>& m, const Eigen::VectorXd& beta,
                                   Velocity<double> u_N) {
  const int n = m.trailer_count();
  Eigen::VectorXd d(n);
  for (int i = n - 1; i >= 0; --i) {
    const Velocity<double> prev = detail::apply_inverse_joint(
        m.lengths()[i], m.hitch_offsets()[i], std::cos(beta[i]), std::sin(beta[i]), u_N);
    d[i] = prev[0] - u_N[0];
    u_N = prev;
  }
  return d;
}

/// Which way integrate_joint_reference() runs.
enum class JointIntegration : unsigned char {
  backward,  ///< from t_K back to t_0: stable where the segment pulls (sigma L_hi > 0)
  forward,   ///< from t_0 on to t_K: stable where it pushes (sigma L_hi < 0)
};

/// RK4 of joint_rates() on the grid t_k = t0 + k dt, k = 0..K (K >= 0), with u_N = u_N_at(t)
/// (a callable double -> Velocity<double>). `boundary` is beta at t_K (backward) or at t_0
/// (forward). Returns beta_r at every grid point (K + 1 vectors of dim N).
template <typename UnicycleAt>
std::vector<Eigen::VectorXd> integrate_joint_reference(const Vehicle<double>& m,
                                                       const UnicycleAt& u_N_at, double t0,
                                                       double dt, int K,
                                                       const Eigen::VectorXd& boundary,
                                                       JointIntegration direction) {
  auto beta_dot = [&](double t, const Eigen::VectorXd& b) { return joint_rates(m, b, u_N_at(t)); };
  auto rk4 = [&](double t, double h, const Eigen::VectorXd& b) -> Eigen::VectorXd {
    const Eigen::VectorXd k1 = beta_dot(t, b);
    const Eigen::VectorXd k2 = beta_dot(t + h / 2, b + h / 2 * k1);
    const Eigen::VectorXd k3 = beta_dot(t + h / 2, b + h / 2 * k2);
    const Eigen::VectorXd k4 = beta_dot(t + h, b + h * k3);
    return b + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  };
  std::vector<Eigen::VectorXd> beta(std::size_t(K + 1), boundary);
  if (direction == JointIntegration::backward) {
    for (int k = K; k > 0; --k) beta[std::size_t(k - 1)] = rk4(t0 + k * dt, -dt, beta[k]);
  } else {
    for (int k = 0; k < K; ++k) beta[std::size_t(k + 1)] = rk4(t0 + k * dt, dt, beta[k]);
  }
  return beta;
}

}  // namespace ntrailer
