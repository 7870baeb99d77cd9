// Posture estimation of the last trailer (Section 4.2): the proprioceptive Euler prediction
// q_Np(n) = q_N(n-1) + T_p G_N(q_N(n-1)) u~_N(n-1) with u~_N from PbE (the command u_0s carried
// to the last trailer by Eq. 11 with the controller's model and the measured joint angles) or
// MbE (the last trailer's wheel encoders), and the fusion with the camera estimate of Eq. 42.
// Part of the real-time core: noexcept, no allocation, float and double, N fixed or dynamic.
#pragma once

#include <ntrailer/core/check.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/types.hpp>
#include <ntrailer/core/vehicle.hpp>

#include <cmath>

namespace ntrailer {

/// Where the prediction's input u~_N comes from (Section 4.2).
enum class OdometrySource : unsigned char {
  prediction,   ///< PbE: u~_N = J_N ... J_1 u_0s (Eq. 11, controller's model, measured beta)
  measurement,  ///< MbE: u~_N from the last trailer's wheel encoders
};

/// Parameters of the estimator.
template <typename Scalar>
struct EstimatorParams {
  bool enabled{false};
  OdometrySource source{OdometrySource::prediction};
  /// w_2 of Eq. 42 in [0, 1]; w_1 = 1 - w_2. The paper: 0.02 (E1, E2, E4), 0.05 (E3).
  Scalar vision_weight{Scalar(0.02)};
  /// Error of the estimate at t = 0: estimate = truth + initial_error [rad, m, m].
  Posture<Scalar> initial_error{};
};

/// Checks w_2 in [0, 1] and a finite initial error.
template <typename Scalar>
CheckResult check_estimator(const EstimatorParams<Scalar>& e) noexcept {
  if (!(e.vision_weight >= 0 && e.vision_weight <= 1))
    return CheckResult::fail("estimation", -1, "vision_weight", double(e.vision_weight),
                             "must lie in [0, 1] (w_1 + w_2 = 1, Eq. 42)");
  if (!std::isfinite(e.initial_error.theta) || !std::isfinite(e.initial_error.x) ||
      !std::isfinite(e.initial_error.y))
    return CheckResult::fail("estimation", -1, "initial_error", 0, "must be finite");
  return CheckResult::pass();
}

/// The Euler step of the unicycle kinematics (Eq. 4, i = N) over T [s] with input
/// u = [omega, v]: theta + T omega, x + T v cos theta, y + T v sin theta (theta at the start).
template <typename Scalar>
Posture<Scalar> euler_predict(const Posture<Scalar>& q, const Velocity<Scalar>& u,
                              Scalar T) noexcept {
  using std::cos;
  using std::sin;
  return {q.theta + T * u[0], q.x + T * u[1] * cos(q.theta), q.y + T * u[1] * sin(q.theta)};
}

/// Eq. 42 at a vision instant: w_1 q_Np + w_2 q_Ne with w_1 = 1 - w_2, the orientation through
/// the wrapped difference, theta = theta_p + w_2 F(theta_e - theta_p), so that a camera angle on
/// another branch (e.g. -pi vs +pi) moves the estimate by the small true difference only. The
/// result's orientation stays on the prediction's (continuous) branch.
template <typename Scalar>
Posture<Scalar> fuse_postures(const Posture<Scalar>& predicted, const Posture<Scalar>& vision,
                              Scalar w2) noexcept {
  return {predicted.theta + w2 * wrap_to_pi(vision.theta - predicted.theta),
          predicted.x + w2 * (vision.x - predicted.x), predicted.y + w2 * (vision.y - predicted.y)};
}

/// PbE input: u~_N = J_N(beta_N) ... J_1(beta_1) u_0s (Eq. 11) with the controller's model.
template <typename Scalar, int N, typename Derived>
Velocity<Scalar> predicted_last_trailer_velocity(const Vehicle<Scalar, N>& model,
                                                 const Eigen::MatrixBase<Derived>& beta,
                                                 const Velocity<Scalar>& u0s) noexcept {
  return propagate_from_tractor(model, beta, u0s);
}

/// The estimator's state: the current estimate q^_N, continuous in theta.
template <typename Scalar>
class PostureEstimator {
 public:
  explicit PostureEstimator(const EstimatorParams<Scalar>& p) noexcept : p_(p) {}

  /// Starts from `initial` (e.g. a first camera fix); theta is taken as given (continuous).
  void reset(const Posture<Scalar>& initial) noexcept { q_ = initial; }

  /// The proprioceptive step to the next control instant with u~_N(n-1) over T_p [s].
  /// A non-finite input leaves the estimate unchanged and returns false.
  bool predict(const Velocity<Scalar>& u, Scalar control_period) noexcept {
    if (!u.allFinite()) return false;
    q_ = euler_predict(q_, u, control_period);
    return true;
  }

  /// Eq. 42 with a camera estimate (theta on any branch). A non-finite measurement is ignored
  /// (returns false).
  bool fuse(const Posture<Scalar>& vision) noexcept {
    using std::isfinite;
    if (!isfinite(vision.theta) || !isfinite(vision.x) || !isfinite(vision.y)) return false;
    q_ = fuse_postures(q_, vision, p_.vision_weight);
    return true;
  }

  /// q^_N [rad, m, m].
  const Posture<Scalar>& estimate() const noexcept { return q_; }
  const EstimatorParams<Scalar>& params() const noexcept { return p_; }

 private:
  EstimatorParams<Scalar> p_;
  Posture<Scalar> q_{};
};

}  // namespace ntrailer
