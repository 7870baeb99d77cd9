// Beyond the paper: a joint-limit guard and an automatic pull-up recovery around the cascaded
// VFO controller. The paper (Section 5) cannot keep the joint angles in prescribed ranges; this
// does, at the cost of O(N) multiplications per step. Derivation: docs/joint-guard.md.
#pragma once

#include <ntrailer/cascade.hpp>
#include <ntrailer/kinematics.hpp>
#include <ntrailer/scaling.hpp>
#include <ntrailer/vehicle.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ntrailer {

/// Slack [rad, relative to 1 + beta_max] the guard keeps from each limit so that a discrete
/// integration of the motion and rounding cannot cross it: 1e-9 in double, 1e-5 in float.
template <typename Scalar>
inline constexpr Scalar kJointGuardNumericMargin = std::numeric_limits<Scalar>::digits > 30
                                                       ? Scalar(1e-9)
                                                       : Scalar(1e-5);

/// The guard's verdict on one command.
template <typename Scalar>
struct JointGuardFactor {
  Scalar factor{1};        ///< k_g in [0, 1]: the command to apply is k_g u_0
  int limiting_joint{-1};  ///< 0-based joint that sets k_g < 1, or -1
};

namespace detail {
// Largest k in [0, 1] with a k^2 + b k <= c (a >= 0): the joint's excursion over one period,
// bounded above by k r T + k^2 D T^2 / 2, must not exceed the slack c to its limit.
template <typename Scalar>
Scalar largest_admissible_factor(Scalar a, Scalar b, Scalar c) noexcept {
  using std::sqrt;
  if (!(c > 0)) {
    // At (or, through rounding, past) the limit: only a motion away from it is admissible, as
    // long as the net excursion a k^2 + b k stays <= 0.
    if (!(b < 0)) return Scalar(0);
    return a > 0 ? std::min(Scalar(1), -b / a) : Scalar(1);
  }
  if (a + b <= c) return Scalar(1);
  const Scalar disc = sqrt(b * b + Scalar(4) * a * c);
  // Both forms are the positive root; each avoids cancellation on its side of b = 0.
  const Scalar k = b > 0 ? Scalar(2) * c / (b + disc) : (disc - b) / (Scalar(2) * a);
  return std::min(Scalar(1), std::max(Scalar(0), k));
}
}  // namespace detail

/// The joint-limit guard: the largest k_g in [0, 1] such that, with u_0 = k_g u held over the
/// next period T (zero-order hold), no joint of the true continuous motion leaves
/// |beta_i| <= beta_i,max, provided the model is the vehicle and the joints start inside.
///
/// Eq. 10-11 give beta' = A(beta) u_0, linear in u_0. At the current beta the rate r_i is exact;
/// over the period the rate changes by at most D_i tau, where D_i >= |beta_i''| for *any* beta is
/// propagated along the chain from |omega_0|, |v_0| (bounds on |omega_i|, |v_i| and their time
/// derivatives, docs/joint-guard.md). With k_g u both scale: r_i by k_g and D_i by k_g^2, so
///   beta_i(t_k + tau) <= beta_i + k_g r_i tau + k_g^2 D_i tau^2 / 2  for tau in [0, T],
/// convex in tau: the bound holds on the whole period iff it holds at tau = T. Each side of each
/// joint gives a k_g^2 (D_i T^2 / 2) +- k_g r_i T <= beta_i,max -+ beta_i; the guard takes the
/// smallest largest root. The margin D_i T^2 / 2 is what the zero-order hold and the motion's
/// curvature within the period can add; no integration scheme enters the bound.
/// Direction and sense of u are kept, so the tractor's curvature is too. noexcept, no allocation.
template <typename Scalar, int N, typename Derived>
JointGuardFactor<Scalar> joint_guard_factor(const Vehicle<Scalar, N>& model,
                                            const Eigen::MatrixBase<Derived>& beta,
                                            const Velocity<Scalar>& u, Scalar period) noexcept {
  using std::abs;
  using std::cos;
  using std::hypot;
  using std::sin;
  JointGuardFactor<Scalar> out;
  // Exact velocities at the current beta (Eq. 8), and bounds valid for every beta.
  Velocity<Scalar> w = u;
  Scalar Om = abs(u[0]), V = abs(u[1]);  // >= |omega_(i-1)|, |v_(i-1)|
  Scalar dOm = 0, dV = 0;                // >= |omega_(i-1)'|, |v_(i-1)'| (u_0 is held)
  const Scalar half_T2 = period * period / Scalar(2);
  for (int i = 0; i < model.trailer_count(); ++i) {
    const Scalar L = model.lengths()[i], Lh = abs(model.hitch_offsets()[i]);
    const Velocity<Scalar> next = detail::apply_joint(
        L, model.hitch_offsets()[i], Scalar(cos(beta[i])), Scalar(sin(beta[i])), w);
    const Scalar rate = w[0] - next[0];  // beta_i' = omega_(i-1) - omega_i (Eq. 10)
    w = next;
    // |omega_i| = |-L_h c omega + s v| / L <= hypot(L_h omega, v) / L, |v_i| <= hypot(L_h omega,
    // v).
    const Scalar Om_i = hypot(Lh * Om, V) / L, V_i = hypot(Lh * Om, V);
    const Scalar B = Om + Om_i;  // >= |beta_i'|
    // Differentiating Eq. 8 in time with beta_i' bounded by B:
    // |omega_i'| <= (L_h (|omega'| + B |omega|) + |v'| + B |v|) / L, |v_i'| <= L (that numerator).
    const Scalar num = Lh * (dOm + B * Om) + dV + B * V;
    const Scalar dOm_i = num / L, dV_i = num;
    const Scalar D = dOm + dOm_i;  // >= |beta_i''|
    Om = Om_i, V = V_i, dOm = dOm_i, dV = dV_i;

    const Scalar limit = model.joint_limits()[i];
    if (!(limit < Constants<Scalar>::infinity())) continue;
    // The bound is for the continuous motion; kNumericMargin keeps a discrete integration of it
    // (RK4 at these step sizes errs by < 1e-12 rad per period) and rounding inside too.
    const Scalar margin = kJointGuardNumericMargin<Scalar> * (Scalar(1) + limit);
    const Scalar a = D * half_T2, b = rate * period;
    const Scalar k = std::min(detail::largest_admissible_factor(a, b, limit - margin - beta[i]),
                              detail::largest_admissible_factor(a, -b, limit - margin + beta[i]));
    if (k < out.factor) {
      out.factor = k;
      out.limiting_joint = i;
    }
  }
  return out;
}

/// Which law the guarded controller applies at an instant.
enum class GuardMode : unsigned char {
  task = 0,  ///< the cascaded VFO command, unguarded (k_g = 1)
  guarded,   ///< the cascaded VFO command scaled down by the guard (k_g < 1)
  pull_up,   ///< recovery: straight forward driving that lines the chain up
  resumed,   ///< back on the task after a pull-up
};

constexpr const char* to_string(GuardMode m) noexcept {
  switch (m) {
    case GuardMode::task:
      return "task";
    case GuardMode::guarded:
      return "guarded";
    case GuardMode::pull_up:
      return "pull_up";
    case GuardMode::resumed:
      return "resumed";
  }
  return "unknown";
}

/// Tuning of the guard and of the recovery.
template <typename Scalar>
struct JointGuardParams {
  bool guard{true};                      ///< scale commands so that no joint crosses its limit
  bool recovery{true};                   ///< pull up when the guard blocks progress
  Scalar control_period{Scalar(0.01)};   ///< T [s] over which each command is held, > 0
  Scalar block_factor{Scalar(0.1)};      ///< k_g below this counts as blocked, in [0, 1)
  Scalar block_time{Scalar(0.5)};        ///< [s] blocked this long (unfinished task) -> pull-up
  Scalar release_fraction{Scalar(0.2)};  ///< pull-up ends once every |beta_i| <= this * beta_i,max
  Scalar pull_up_speed{Scalar(0.1)};     ///< v_0 of the pull-up [m/s], > 0 (wheel limits apply)
  Scalar max_pull_up_time{Scalar(15)};   ///< [s] a pull-up longer than this gives up and resumes
  /// [rad] the pull-up also waits until |F(theta_a - theta_N)| <= this
  Scalar pull_up_alignment{Scalar(0.2)};
  /// steering gain of the pull-up, relative to v_p / L_1 (dimensionless, > 0)
  Scalar pull_up_gain{Scalar(3)};
};

/// Checks the guard's parameters.
template <typename Scalar>
CheckResult check_joint_guard(const JointGuardParams<Scalar>& p) noexcept {
  using std::isfinite;
  if (!isfinite(p.control_period) || !(p.control_period > 0))
    return CheckResult::fail("joint_guard", -1, "control_period", double(p.control_period),
                             "must be > 0");
  if (!(p.block_factor >= 0 && p.block_factor < 1))
    return CheckResult::fail("joint_guard", -1, "block_factor", double(p.block_factor),
                             "must lie in [0, 1)");
  if (!isfinite(p.block_time) || !(p.block_time >= 0))
    return CheckResult::fail("joint_guard", -1, "block_time", double(p.block_time), "must be >= 0");
  if (!(p.release_fraction > 0 && p.release_fraction < 1))
    return CheckResult::fail("joint_guard", -1, "release_fraction", double(p.release_fraction),
                             "must lie in (0, 1)");
  if (!isfinite(p.pull_up_speed) || !(p.pull_up_speed > 0))
    return CheckResult::fail("joint_guard", -1, "pull_up_speed", double(p.pull_up_speed),
                             "must be > 0");
  if (!isfinite(p.max_pull_up_time) || !(p.max_pull_up_time > 0))
    return CheckResult::fail("joint_guard", -1, "max_pull_up_time", double(p.max_pull_up_time),
                             "must be > 0");
  return CheckResult::pass();
}

/// What the guarded controller did at an instant, besides its ControlOutput.
template <typename Scalar>
struct GuardReport {
  GuardMode mode{GuardMode::task};
  Scalar factor{1};        ///< k_g applied to the command (1 when the guard is off)
  int limiting_joint{-1};  ///< 0-based
  int pull_ups{0};         ///< pull-ups started so far
  int timeouts{0};         ///< pull-ups that gave up after max_pull_up_time
};

/// The cascaded VFO controller inside a joint-limit guard with pull-up recovery.
///
/// Each step: the cascaded command u_0s (Eq. 20-40) is scaled by the guard's k_g. When k_g stays
/// below `block_factor` for `block_time` while the task is unfinished, the controller switches to
/// the pull-up: u_0 = [0, +pull_up_speed], straight forward driving, through the same wheel
/// scaling and guard. Forward driving with omega_0 = 0 lines the chain up: beta_1' =
/// -(v_0 / L_1) sin beta_1, and each following joint is driven by a decaying omega_(i-1) plus
/// its own -(v_(i-1) / L_i) sin beta_i (lower-triangular, stable). The pull-up ends when every
/// |beta_i| <= release_fraction beta_i,max, and the task resumes: the same goal for a set-point;
/// for tracking, the reference runs on in time and the controller catches up with it.
template <typename Scalar, int N = kDynamic>
class JointLimitedController {
 public:
  using Joints = JointVector<Scalar, N>;

  /// Throws InvalidParameter when a parameter breaks its rule.
  JointLimitedController(const Vehicle<Scalar, N>& model, const ControllerParams<Scalar>& params,
                         const JointGuardParams<Scalar>& guard)
      : controller_(model, params), guard_(guard) {
    if (const CheckResult c = check_joint_guard(guard); !c) detail::raise(c);
  }

  /// One control step (see CascadedVfoController::step); the returned command is guarded.
  /// noexcept, no allocation. report() tells the mode and the guard factor.
  ControlOutput<Scalar> step(const ReferenceSample<Scalar>& reference, const Posture<Scalar>& q_N,
                             const Eigen::Ref<const Joints>& beta) noexcept {
    ControlOutput<Scalar> out = controller_.step(reference, q_N, beta);
    if (out.status == ControlStatus::invalid_input) return out;
    const Vehicle<Scalar, N>& model = controller_.model();

    if (mode_ == GuardMode::pull_up) {
      pull_up_time_ += guard_.control_period;
      if (lined_up(model, beta, q_N) || pull_up_time_ > guard_.max_pull_up_time) {
        if (pull_up_time_ > guard_.max_pull_up_time) ++report_.timeouts;
        mode_ = GuardMode::resumed;
        blocked_time_ = 0;
      }
    }

    JointGuardFactor<Scalar> g = guard(model, beta, out.command);
    if (mode_ != GuardMode::pull_up) {
      const bool unfinished = out.status == ControlStatus::ok;
      if (guard_.recovery && unfinished && g.factor < guard_.block_factor)
        blocked_time_ += guard_.control_period;
      else
        blocked_time_ = 0;
      if (guard_.recovery && blocked_time_ > guard_.block_time) {
        mode_ = GuardMode::pull_up;  // from this instant on
        pull_up_time_ = 0;
        ++report_.pull_ups;
      } else if (mode_ != GuardMode::resumed) {
        mode_ = g.factor < 1 ? GuardMode::guarded : GuardMode::task;
      }
    }
    if (mode_ == GuardMode::pull_up) {
      const Velocity<Scalar> nominal = pull_up_command(q_N, beta);
      const ScaledCommand<Scalar> s = scale_command(model.tractor(), nominal);
      out.nominal = nominal;
      out.phi = propagate_from_tractor(model, beta, s.command);
      out.scale = s.scale;
      out.saturated = s.saturated;
      out.status = ControlStatus::ok;
      out.command = s.command;
      g = guard(model, beta, out.command);
    }
    out.command = g.factor * out.command;
    out.wheels = wheel_speeds(model.tractor(), out.command);
    report_.mode = (mode_ == GuardMode::resumed && g.factor < 1) ? GuardMode::guarded : mode_;
    report_.factor = g.factor;
    report_.limiting_joint = g.limiting_joint;
    return out;
  }

  const GuardReport<Scalar>& report() const noexcept { return report_; }
  const CascadedVfoController<Scalar, N>& controller() const noexcept { return controller_; }
  const JointGuardParams<Scalar>& guard_params() const noexcept { return guard_; }

  void reset() noexcept {
    controller_.reset();
    mode_ = GuardMode::task;
    blocked_time_ = pull_up_time_ = 0;
    report_ = GuardReport<Scalar>{};
  }

 private:
  JointGuardFactor<Scalar> guard(const Vehicle<Scalar, N>& model,
                                 const Eigen::Ref<const Joints>& beta,
                                 const Velocity<Scalar>& u) const noexcept {
    return guard_.guard ? joint_guard_factor(model, beta, u, guard_.control_period)
                        : JointGuardFactor<Scalar>{};
  }

  // The pull-up is done when every joint is back within release_fraction of its limit and the
  // last trailer faces the VFO's auxiliary orientation theta_a within pull_up_alignment.
  bool lined_up(const Vehicle<Scalar, N>& model, const Eigen::Ref<const Joints>& beta,
                const Posture<Scalar>& q_N) const noexcept {
    using std::abs;
    for (int i = 0; i < model.trailer_count(); ++i)
      if (abs(beta[i]) > guard_.release_fraction * model.joint_limits()[i]) return false;
    return abs(wrap_to_pi(controller_.memory().theta_a - q_N.theta)) <= guard_.pull_up_alignment;
  }

  // Pull-up law: forward at pull_up_speed, steering the tractor towards theta_a (the heading the
  // VFO wants the last trailer to have). Driving forward, the trailers line up behind the
  // tractor (theta_N -> theta_0), so the task resumes with a straight chain that already faces
  // theta_a: the VFO then asks little turning of the last trailer and the joints stay small.
  // omega_0 = (v_p / L_1) F(theta_a - theta_0): the turning rate the first trailer follows.
  Velocity<Scalar> pull_up_command(const Posture<Scalar>& q_N,
                                   const Eigen::Ref<const Joints>& beta) const noexcept {
    const Scalar theta_0 = q_N.theta + beta.sum();
    const Scalar gain =
        guard_.pull_up_gain * guard_.pull_up_speed / controller_.model().lengths()[0];
    return {gain * wrap_to_pi(controller_.memory().theta_a - theta_0), guard_.pull_up_speed};
  }

  CascadedVfoController<Scalar, N> controller_;
  JointGuardParams<Scalar> guard_;
  GuardMode mode_{GuardMode::task};
  Scalar blocked_time_{0};
  Scalar pull_up_time_{0};
  GuardReport<Scalar> report_;
};

}  // namespace ntrailer
