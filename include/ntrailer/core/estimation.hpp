// Posture estimation of the last trailer (Section 4.2): the proprioceptive Euler prediction
// q_Np(n) = q_N(n-1) + T_p G_N(q_N(n-1)) u~_N(n-1) with u~_N from PbE (the command u_0s carried
// to the last trailer by Eq. 11 with the controller's model and the measured joint angles) or
// MbE (the last trailer's wheel encoders), and the fusion with the camera estimate of Eq. 42.
// Beyond the paper: a frame delivered d control periods after its capture is fused at the
// instant it was captured and the odometry increments since then are applied again (a fixed ring
// buffer of the last states and increments), and an extended Kalman filter on the same buffer
// (PostureEkf). Part of the real-time core: noexcept, no allocation, float and double, N fixed or
// dynamic. docs/estimation.md derives both and measures them.
#pragma once

#include <ntrailer/core/check.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/types.hpp>
#include <ntrailer/core/vehicle.hpp>

#include <Eigen/Core>

#include <array>
#include <cmath>

namespace ntrailer {

/// Control periods a delayed frame may lag behind the estimate and still be fused at its
/// capture instant: the size of the estimators' history buffers (fixed at compile time).
inline constexpr int kMaxFusionDelay = 32;

/// Which estimator fuses odometry and camera (Section 4.2 and docs/estimation.md).
enum class EstimationMethod : unsigned char {
  complementary,  ///< Eq. 42: fixed weights w_1 = 1 - w_2, w_2 = vision_weight
  ekf,            ///< extended Kalman filter on the last trailer's posture (PostureEkf)
};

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
  /// Fuse each camera frame at its capture instant and re-apply the odometry since then
  /// (no effect without camera latency); false: Eq. 42 as published, the frame taken as current.
  bool latency_compensation{true};
  EstimationMethod method{EstimationMethod::complementary};
  /// EKF: std. dev. of the odometry input u~_N beyond the encoder quantisation (unmodelled drive
  /// lag, slip, model error): omega_N [rad/s] and v_N [m/s], >= 0.
  Scalar angular_rate_noise{Scalar(0.005)};
  Scalar speed_noise{Scalar(0.005)};
  /// EKF: std. dev. of the estimate at t = 0, orientation [rad] and each position [m], > 0.
  Scalar initial_orientation_std{Scalar(0.02)};
  Scalar initial_position_std{Scalar(0.005)};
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
  const Scalar nonneg[2] = {e.angular_rate_noise, e.speed_noise};
  const char* nonneg_names[2] = {"angular_rate_noise", "speed_noise"};
  for (int i = 0; i < 2; ++i)
    if (!std::isfinite(nonneg[i]) || !(nonneg[i] >= 0))
      return CheckResult::fail("estimation", -1, nonneg_names[i], double(nonneg[i]),
                               "must be a finite number >= 0");
  const Scalar pos[2] = {e.initial_orientation_std, e.initial_position_std};
  const char* pos_names[2] = {"initial_orientation_std", "initial_position_std"};
  for (int i = 0; i < 2; ++i)
    if (!std::isfinite(pos[i]) || !(pos[i] > 0))
      return CheckResult::fail("estimation", -1, pos_names[i], double(pos[i]),
                               "must be a finite number > 0");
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

/// Jacobians of euler_predict at (q, u) over T: F = d q+ / d q and G = d q+ / d u, rows and
/// columns in the order [theta, x, y] and [omega, v] (the EKF's linearisation, Eq. 4 at i = N).
template <typename Scalar>
struct EulerJacobians {
  Eigen::Matrix<Scalar, 3, 3> F;
  Eigen::Matrix<Scalar, 3, 2> G;
};

template <typename Scalar>
EulerJacobians<Scalar> euler_jacobians(const Posture<Scalar>& q, const Velocity<Scalar>& u,
                                       Scalar T) noexcept {
  using std::cos;
  using std::sin;
  const Scalar c = cos(q.theta), s = sin(q.theta);
  EulerJacobians<Scalar> j;
  j.F << 1, 0, 0, -T * u[1] * s, 1, 0, T * u[1] * c, 0, 1;
  j.G << T, 0, 0, T * c, 0, T * s;
  return j;
}

/// The last `Capacity` control instants of an estimator: at each, the state after every fusion
/// at that instant (and its covariance, for the EKF) and the odometry increment that led on to
/// the next instant. A fixed ring: no allocation, oldest entries overwritten.
template <typename Scalar, int Capacity = kMaxFusionDelay>
class EstimatorHistory {
 public:
  static_assert(Capacity >= 1, "the history holds at least one past instant");
  using Covariance = Eigen::Matrix<Scalar, 3, 3>;
  struct Entry {
    Posture<Scalar> q{};
    Covariance P{Covariance::Zero()};
    Velocity<Scalar> u{Velocity<Scalar>::Zero()};  ///< increment to the next instant
    Velocity<Scalar> u_variance{Velocity<Scalar>::Zero()};
    Scalar T{0};  ///< its duration [s]
  };

  void reset(const Posture<Scalar>& q, const Covariance& P) noexcept {
    head_ = 0;
    size_ = 1;
    e_[0] = Entry{q, P};
  }
  /// Records the increment from the current instant and opens the next one with (q, P).
  void push(const Velocity<Scalar>& u, const Velocity<Scalar>& u_variance, Scalar T,
            const Posture<Scalar>& q, const Covariance& P) noexcept {
    Entry& now = e_[head_];
    now.u = u;
    now.u_variance = u_variance;
    now.T = T;
    head_ = (head_ + 1) % kSlots;
    e_[head_] = Entry{q, P};
    if (size_ < kSlots) ++size_;
  }
  /// Whether the instant `steps_ago` control periods back is still held (0: the current one).
  bool holds(int steps_ago) const noexcept { return steps_ago >= 0 && steps_ago < size_; }
  Entry& at(int steps_ago) noexcept { return e_[(head_ - steps_ago + kSlots) % kSlots]; }
  const Entry& at(int steps_ago) const noexcept {
    return e_[(head_ - steps_ago + kSlots) % kSlots];
  }

 private:
  static constexpr int kSlots = Capacity + 1;
  std::array<Entry, kSlots> e_{};
  int head_{0};
  int size_{0};
};

/// The estimator's state: the current estimate q^_N, continuous in theta, and the history that
/// lets a delayed frame be fused at its capture instant.
template <typename Scalar, int Capacity = kMaxFusionDelay>
class PostureEstimator {
 public:
  explicit PostureEstimator(const EstimatorParams<Scalar>& p) noexcept : p_(p) {
    history_.reset(q_, Covariance::Zero());
  }

  /// Starts from `initial` (e.g. a first camera fix); theta is taken as given (continuous).
  void reset(const Posture<Scalar>& initial) noexcept {
    q_ = initial;
    history_.reset(q_, Covariance::Zero());
  }

  /// The proprioceptive step to the next control instant with u~_N(n-1) over T_p [s].
  /// A non-finite input leaves the estimate unchanged and returns false.
  bool predict(const Velocity<Scalar>& u, Scalar control_period) noexcept {
    if (!u.allFinite()) return false;
    q_ = euler_predict(q_, u, control_period);
    history_.push(u, Velocity<Scalar>::Zero(), control_period, q_, Covariance::Zero());
    return true;
  }

  /// Eq. 42 with a camera estimate (theta on any branch) taken as current. A non-finite
  /// measurement is ignored (returns false).
  bool fuse(const Posture<Scalar>& vision) noexcept { return fuse(vision, 0); }

  /// Eq. 42 with a frame captured `steps_ago` control periods before the current instant: fused
  /// with the estimate of that instant, q(c) <- w_1 q(c) + w_2 q_Ne(c), and carried to now by the
  /// increments recorded since, q(j + 1) = q(j) + T G_N(q(j)) u~_N(j) (Section 4.2's Euler step).
  /// With steps_ago = 0 this is the published Eq. 42. Returns false (estimate unchanged) for a
  /// non-finite frame or one older than the history.
  bool fuse(const Posture<Scalar>& vision, int steps_ago) noexcept {
    using std::isfinite;
    if (!isfinite(vision.theta) || !isfinite(vision.x) || !isfinite(vision.y)) return false;
    if (!history_.holds(steps_ago)) return false;
    Posture<Scalar> q = fuse_postures(history_.at(steps_ago).q, vision, p_.vision_weight);
    history_.at(steps_ago).q = q;
    for (int j = steps_ago; j > 0; --j) {
      const auto& e = history_.at(j);
      q = euler_predict(q, e.u, e.T);
      history_.at(j - 1).q = q;
    }
    q_ = q;
    return true;
  }

  /// q^_N [rad, m, m].
  const Posture<Scalar>& estimate() const noexcept { return q_; }
  const EstimatorParams<Scalar>& params() const noexcept { return p_; }

 private:
  using Covariance = Eigen::Matrix<Scalar, 3, 3>;
  EstimatorParams<Scalar> p_;
  Posture<Scalar> q_{};
  EstimatorHistory<Scalar, Capacity> history_{};
};

/// Variance of the camera's error per component [rad^2, m^2, m^2]: its noise plus the
/// quantisation of a mid-tread quantiser of step D, uniform on [-D/2, D/2]: D^2 / 12.
template <typename Scalar>
Eigen::Matrix<Scalar, 3, 1> camera_variance(Scalar orientation_noise, Scalar orientation_step,
                                            Scalar position_noise, Scalar position_step) noexcept {
  const Scalar vt =
      orientation_noise * orientation_noise + orientation_step * orientation_step / Scalar(12);
  const Scalar vp = position_noise * position_noise + position_step * position_step / Scalar(12);
  return {vt, vp, vp};
}

/// The extended Kalman filter on the last trailer's posture x = [theta, x, y]: process model the
/// Euler step of Section 4.2 driven by the odometry u~_N (PbE or MbE) with input covariance
/// Sigma_u, P+ = F P F^T + G Sigma_u G^T; measurement the camera, z = x + e with covariance R,
/// the orientation innovation wrapped, F(theta_e - theta); the Joseph form keeps P symmetric
/// positive. A delayed frame updates the state of its capture instant, and the recorded increments
/// carry state and covariance to now. noexcept, no allocation.
template <typename Scalar, int Capacity = kMaxFusionDelay>
class PostureEkf {
 public:
  using Covariance = Eigen::Matrix<Scalar, 3, 3>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;

  /// `camera_var`: R's diagonal [rad^2, m^2, m^2] (camera_variance).
  PostureEkf(const EstimatorParams<Scalar>& p, const Vector3& camera_var) noexcept
      : p_(p), R_(camera_var.asDiagonal()) {
    reset(q_);
  }

  /// Starts from `initial` with P = diag(initial_orientation_std^2, initial_position_std^2 x 2).
  void reset(const Posture<Scalar>& initial) noexcept {
    q_ = initial;
    const Scalar st = p_.initial_orientation_std, sp = p_.initial_position_std;
    P_ = Vector3(st * st, sp * sp, sp * sp).asDiagonal();
    history_.reset(q_, P_);
  }

  /// The prediction with u~_N over T [s]; `u_variance`: the input's variance from the encoders'
  /// resolution [rad^2/s^2, m^2/s^2], to which the parameters' angular_rate_noise^2 and
  /// speed_noise^2 are added. Non-finite input: unchanged, false.
  bool predict(const Velocity<Scalar>& u, const Velocity<Scalar>& u_variance,
               Scalar control_period) noexcept {
    if (!u.allFinite() || !u_variance.allFinite()) return false;
    step(q_, P_, u, u_variance, control_period);
    history_.push(u, u_variance, control_period, q_, P_);
    return true;
  }

  /// The update with a camera frame captured `steps_ago` periods back (0: current). Returns
  /// false (unchanged) for a non-finite frame or one older than the history.
  bool fuse(const Posture<Scalar>& vision, int steps_ago = 0) noexcept {
    using std::isfinite;
    if (!isfinite(vision.theta) || !isfinite(vision.x) || !isfinite(vision.y)) return false;
    if (!history_.holds(steps_ago)) return false;
    auto& c = history_.at(steps_ago);
    Posture<Scalar> q = c.q;
    Covariance P = c.P;
    update(q, P, vision);
    c.q = q;
    c.P = P;
    for (int j = steps_ago; j > 0; --j) {
      const auto& e = history_.at(j);
      step(q, P, e.u, e.u_variance, e.T);
      history_.at(j - 1).q = q;
      history_.at(j - 1).P = P;
    }
    q_ = q;
    P_ = P;
    return true;
  }

  const Posture<Scalar>& estimate() const noexcept { return q_; }
  /// P [rad^2, m^2 ...], rows and columns [theta, x, y].
  const Covariance& covariance() const noexcept { return P_; }
  const EstimatorParams<Scalar>& params() const noexcept { return p_; }

 private:
  void step(Posture<Scalar>& q, Covariance& P, const Velocity<Scalar>& u,
            const Velocity<Scalar>& u_variance, Scalar T) const noexcept {
    const EulerJacobians<Scalar> j = euler_jacobians(q, u, T);
    const Scalar sw = p_.angular_rate_noise, sv = p_.speed_noise;
    const Eigen::Matrix<Scalar, 2, 1> var(u_variance[0] + sw * sw, u_variance[1] + sv * sv);
    q = euler_predict(q, u, T);
    P = j.F * P * j.F.transpose() + j.G * var.asDiagonal() * j.G.transpose();
  }

  void update(Posture<Scalar>& q, Covariance& P, const Posture<Scalar>& z) const noexcept {
    // H = I: the camera measures the posture itself.
    const Vector3 y(wrap_to_pi(z.theta - q.theta), z.x - q.x, z.y - q.y);
    const Covariance S = P + R_;
    Covariance S_inv;
    // An exact camera on a collapsed P leaves S singular: no update then.
    if (!inverse_spd(S, S_inv)) return;
    const Covariance K = P * S_inv;
    const Vector3 dx = K * y;
    q = {q.theta + dx[0], q.x + dx[1], q.y + dx[2]};
    const Covariance I_K = Covariance::Identity() - K;
    P = I_K * P * I_K.transpose() + K * R_ * K.transpose();
    P = Scalar(0.5) * (P + P.transpose());
  }

  /// The inverse of a symmetric positive 3x3 by its adjugate; false if S is not invertible.
  static bool inverse_spd(const Covariance& S, Covariance& inv) noexcept {
    Covariance A;
    A(0, 0) = S(1, 1) * S(2, 2) - S(1, 2) * S(2, 1);
    A(0, 1) = S(0, 2) * S(2, 1) - S(0, 1) * S(2, 2);
    A(0, 2) = S(0, 1) * S(1, 2) - S(0, 2) * S(1, 1);
    A(1, 0) = S(1, 2) * S(2, 0) - S(1, 0) * S(2, 2);
    A(1, 1) = S(0, 0) * S(2, 2) - S(0, 2) * S(2, 0);
    A(1, 2) = S(0, 2) * S(1, 0) - S(0, 0) * S(1, 2);
    A(2, 0) = S(1, 0) * S(2, 1) - S(1, 1) * S(2, 0);
    A(2, 1) = S(0, 1) * S(2, 0) - S(0, 0) * S(2, 1);
    A(2, 2) = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
    const Scalar det = S(0, 0) * A(0, 0) + S(0, 1) * A(1, 0) + S(0, 2) * A(2, 0);
    const Scalar scale = S(0, 0) * S(1, 1) * S(2, 2);
    if (!(det > Scalar(16) * Constants<Scalar>::epsilon() * scale) || !std::isfinite(det))
      return false;
    inv = A / det;
    return inv.allFinite();
  }

  EstimatorParams<Scalar> p_;
  Covariance R_;
  Posture<Scalar> q_{};
  Covariance P_{Covariance::Zero()};
  EstimatorHistory<Scalar, Capacity> history_{};
};

}  // namespace ntrailer
