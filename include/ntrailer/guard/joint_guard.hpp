// Beyond the paper: a joint-limit guard and an automatic pull-up recovery around the cascaded
// VFO controller. The paper (Section 5) cannot keep the joint angles in prescribed ranges; this
// does, at the cost of O(N) multiplications per step. Derivation: docs/joint-guard.md.
#pragma once

#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/joint_bound.hpp>
#include <ntrailer/core/joint_filter.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/scaling.hpp>
#include <ntrailer/core/vehicle.hpp>
#include <ntrailer/reference/reference.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace ntrailer {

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

/// How the guard keeps the joints inside their limits.
enum class JointGuardLaw : unsigned char {
  scale = 0,  ///< k_g u_0: the largest factor that keeps the limits over the period (slows down)
  filter,     ///< the joint-limit filter (core/joint_filter.hpp): turns away at full speed
};

constexpr const char* to_string(JointGuardLaw m) noexcept {
  return m == JointGuardLaw::filter ? "filter" : "scale";
}

/// Tuning of the guard and of the recovery.
template <typename Scalar>
struct JointGuardParams {
  bool guard{true};                         ///< scale commands so that no joint crosses its limit
  JointGuardLaw law{JointGuardLaw::scale};  ///< the guard's law (YAML `mode`)
  Scalar filter_rate{Scalar(4)};            ///< law filter: JointFilterParams::rate [1/s]
  Scalar filter_turn_length{Scalar(0.05)};  ///< law filter: JointFilterParams::turn_length [m]
  bool recovery{true};                      ///< pull up when the guard blocks progress
  Scalar control_period{Scalar(0.01)};      ///< T [s] over which each command is held, > 0
  Scalar block_factor{Scalar(0.1)};         ///< k_g below this counts as blocked, in [0, 1)
  Scalar block_time{Scalar(0.5)};           ///< [s] blocked this long (unfinished task) -> pull-up
  Scalar release_fraction{Scalar(0.2)};  ///< pull-up ends once every |beta_i| <= this * beta_i,max
  Scalar pull_up_speed{Scalar(0.15)};    ///< v_0 of the pull-up [m/s], > 0 (wheel limits apply)
  Scalar max_pull_up_time{Scalar(30)};   ///< [s] a pull-up longer than this gives up and resumes
  /// [rad] the pull-up also waits until |F(theta_a - theta_N)| <= this
  Scalar pull_up_alignment{Scalar(0.2)};
  /// steering gain of the pull-up, relative to v_p / L_1 (dimensionless, > 0)
  Scalar pull_up_gain{Scalar(3)};
  /// share of the smallest beta_i,max a steady turn of the pull-up may need, in (0, 1): caps the
  /// pull-up's tractor curvature, so that the forward-stable chain settles inside the limits
  Scalar pull_up_turn_fraction{Scalar(0.5)};
  /// [rad] the guard holds |beta_i| <= beta_i,max - reserve on the model: room for what it does
  /// not see (a drive's lag, encoder and estimation errors); >= 0, below every limit
  Scalar reserve{0};
  /// backward parking (set-point, sigma = -1): the pull-up drives onto the goal's approach axis
  /// and releases once the last trailer is this far ahead of the goal [chain lengths, >= 0]...
  Scalar approach_distance{Scalar(1)};
  /// ...and within this lateral offset of the axis [chain lengths, > 0]
  Scalar approach_offset{Scalar(0.02)};
  /// set-point: release the pull-up as soon as a rollout of the guarded VFO on the model, from
  /// the current state, reaches the goal without blocking (rather than by the geometric rule)
  bool predictive_release{true};
  /// [s] how far the rollout looks ahead, > 0 (a rollout that neither blocks nor finishes
  /// within it counts as feasible)
  Scalar release_horizon{Scalar(60)};
  /// [s] between two rollouts during a pull-up, > 0
  Scalar release_check_interval{Scalar(0.5)};
};

/// The filter's parameters among the guard's.
template <typename Scalar>
JointFilterParams<Scalar> filter_params(const JointGuardParams<Scalar>& p) noexcept {
  return JointFilterParams<Scalar>{p.filter_rate, p.filter_turn_length};
}

/// The guard's law applied to one command u_0 at joints beta: k_g u_0 (law scale, `factor` =
/// k_g) or the filtered command (law filter, `factor` = its progress); `factor` is what the
/// recovery compares with block_factor. noexcept, no allocation.
template <typename Scalar>
struct GuardedCommand {
  Velocity<Scalar> command{Velocity<Scalar>::Zero()};
  Scalar factor{1};
  int limiting_joint{-1};
};

template <typename Scalar, int N, typename Derived>
GuardedCommand<Scalar> guard_command(const Vehicle<Scalar, N>& model,
                                     const Eigen::MatrixBase<Derived>& beta,
                                     const Velocity<Scalar>& u, const JointGuardParams<Scalar>& p,
                                     JointFilter<Scalar, N>& filter) noexcept {
  if (!p.guard) return {u, Scalar(1), -1};
  if (p.law == JointGuardLaw::filter) {
    const FilteredCommand<Scalar> f =
        filter.filter(model, beta, u, filter_params(p), p.control_period, p.reserve);
    return {f.command, f.progress, f.limiting_joint};
  }
  // Far from every limit the guard's answer is k_g = 1 (joint_guard_inactive's derivation),
  // found without its N sine-cosine pairs and 2 N hypot.
  if (joint_guard_inactive(model, beta, u, p.control_period, p.reserve)) return {u, Scalar(1), -1};
  const JointGuardFactor<Scalar> g =
      joint_guard_factor(model, beta, u, p.control_period, p.reserve);
  return {g.factor * u, g.factor, g.limiting_joint};
}

namespace detail {
// The recovery's deadlock watch, one call per step. Law scale: the time k_g has stayed below
// block_factor, reset by any step above it. Law filter: the same on the progress averaged over
// block_time (a first-order filter with that time constant, from 1), since a filter held at its
// barriers flickers above the threshold from one step to the next without getting anywhere.
template <typename Scalar>
struct BlockWatch {
  Scalar time{0};
  Scalar average{1};
  // Whether the task counts as blocked after this step; `counts`: the step may count.
  bool update(Scalar factor, bool counts, const JointGuardParams<Scalar>& p) noexcept {
    if (p.law == JointGuardLaw::filter) {
      average += std::min(Scalar(1), p.control_period / p.block_time) * (factor - average);
      factor = average;
    }
    time = counts && factor < p.block_factor ? time + p.control_period : Scalar(0);
    return time > p.block_time;
  }
};
}  // namespace detail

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
  if (!isfinite(p.pull_up_alignment) || !(p.pull_up_alignment > 0))
    return CheckResult::fail("joint_guard", -1, "pull_up_alignment", double(p.pull_up_alignment),
                             "must be > 0");
  if (!isfinite(p.pull_up_gain) || !(p.pull_up_gain > 0))
    return CheckResult::fail("joint_guard", -1, "pull_up_gain", double(p.pull_up_gain),
                             "must be > 0");
  if (!(p.pull_up_turn_fraction > 0 && p.pull_up_turn_fraction < 1))
    return CheckResult::fail("joint_guard", -1, "pull_up_turn_fraction",
                             double(p.pull_up_turn_fraction), "must lie in (0, 1)");
  if (!isfinite(p.approach_distance) || !(p.approach_distance >= 0))
    return CheckResult::fail("joint_guard", -1, "approach_distance", double(p.approach_distance),
                             "must be >= 0");
  if (!isfinite(p.approach_offset) || !(p.approach_offset > 0))
    return CheckResult::fail("joint_guard", -1, "approach_offset", double(p.approach_offset),
                             "must be > 0");
  if (!isfinite(p.reserve) || !(p.reserve >= 0))
    return CheckResult::fail("joint_guard", -1, "reserve", double(p.reserve), "must be >= 0");
  if (!isfinite(p.release_horizon) || !(p.release_horizon > 0))
    return CheckResult::fail("joint_guard", -1, "release_horizon", double(p.release_horizon),
                             "must be > 0");
  if (!isfinite(p.release_check_interval) || !(p.release_check_interval > 0))
    return CheckResult::fail("joint_guard", -1, "release_check_interval",
                             double(p.release_check_interval), "must be > 0");
  if (p.law == JointGuardLaw::filter) return check_joint_filter(filter_params(p), p.control_period);
  return CheckResult::pass();
}

/// What the guarded controller did at an instant, besides its ControlOutput.
template <typename Scalar>
struct GuardReport {
  GuardMode mode{GuardMode::task};
  /// k_g applied to the command (1 when the guard is off); law filter: the filtered command's
  /// progress along the cascade's (FilteredCommand::progress)
  Scalar factor{1};
  int limiting_joint{-1};  ///< 0-based
  int pull_ups{0};         ///< pull-ups started so far
  int timeouts{0};         ///< pull-ups that gave up after max_pull_up_time
};

/// The cascaded VFO controller inside a joint-limit guard with pull-up recovery.
///
/// Each step: the cascaded command u_0s (Eq. 20-40) is scaled by the guard's k_g. When k_g stays
/// below `block_factor` for `block_time` while the task is unfinished, the controller switches to
/// the pull-up: forward driving at `pull_up_speed`, through the same wheel scaling and guard.
/// Forward driving lines the chain up: with omega_0 = 0, beta_1' = -(v_0 / L_1) sin beta_1, and
/// each following joint is driven by a decaying omega_(i-1) plus its own -(v_(i-1) / L_i) sin
/// beta_i (lower-triangular, stable). The pull-up steers (docs/joint-guard.md):
///   - backward parking (set-point, sigma = -1): onto the goal's approach axis, the line through
///     the goal point along theta_g, ahead of the goal; from there the VFO backs in straight;
///   - otherwise: towards the VFO's auxiliary heading theta_a;
/// with the tractor's curvature capped at kappa_p, the curvature of the steady forward turn whose
/// joint angles need `pull_up_turn_fraction` of the smallest limit, so that the forward-stable
/// chain settles inside the limits instead of pressing on them. The pull-up ends when every
/// |beta_i| <= release_fraction beta_i,max and the chain is placed (on the approach axis, or
/// facing theta_a), and the task resumes: the same goal for a set-point; for tracking, the
/// reference runs on in time and the controller catches up with it.
template <typename Scalar, int N = kDynamic>
class JointLimitedController {
 public:
  using Joints = JointVector<Scalar, N>;

  /// Throws InvalidParameter when a parameter breaks its rule. Solves the steady turn for kappa_p
  /// (allocates; step() does not).
  JointLimitedController(const Vehicle<Scalar, N>& model, const ControllerParams<Scalar>& params,
                         const JointGuardParams<Scalar>& guard)
      : controller_(model, params),
        guard_(guard),
        probe_(model, params),
        probe_state_(model.trailer_count() + 3),
        probe_work_(model.trailer_count()),
        filter_(model.trailer_count()) {
    if (const CheckResult c = check_joint_guard(guard); !c) detail::raise(c);
    for (int i = 0; i < model.trailer_count(); ++i)
      if (!(guard.reserve < model.joint_limits()[i]))
        detail::raise(CheckResult::fail("joint_guard", i, "reserve", double(guard.reserve),
                                        "must be below every joint limit"));
    for (int i = 0; i < model.trailer_count(); ++i)
      chain_length_ += model.lengths()[i] + std::abs(model.hitch_offsets()[i]);
    pull_up_curvature_ = pull_up_curvature(model, guard.pull_up_turn_fraction, guard.reserve);
  }

  /// kappa_p [1/m]: the largest tractor curvature of a steady forward turn whose joint angles all
  /// stay within `fraction` of the smallest beta_i,max - reserve (pi/2 without limits), either
  /// side.
  static Scalar pull_up_curvature(const Vehicle<Scalar, N>& model, Scalar fraction,
                                  Scalar reserve = 0) {
    Scalar smallest = Constants<Scalar>::pi() / 2;
    for (int i = 0; i < model.trailer_count(); ++i)
      smallest = std::min(smallest, model.joint_limits()[i] - reserve);
    const Scalar allowed = fraction * smallest;
    const Scalar kappa_N = max_steady_curvature(model, Scalar(1), allowed);
    Scalar kappa_0 = Constants<Scalar>::infinity();
    for (const Scalar side : {Scalar(1), Scalar(-1)}) {
      const SteadyTurn<Scalar, N> turn = steady_turn(model, side * kappa_N, Scalar(1), allowed);
      if (turn.feasible && turn.tractor[1] > 0)
        kappa_0 = std::min(kappa_0, std::abs(turn.tractor[0] / turn.tractor[1]));
    }
    return kappa_0;
  }

  /// Lets the tracking task release its pull-ups predictively too: the controller keeps its own
  /// copy of the reference (allocates; call before the loop) and counts time from its first
  /// step, one control_period per step, so step k must be fed the reference at t = k T.
  void set_reference_preview(const ReferenceSampler<Scalar>& reference) {
    preview_.emplace(reference.reference(), reference.sigma());
  }

  /// The release rollout: would the task, resumed now from [beta, q_N] by a fresh VFO inside the
  /// guard, run on the model for release_horizon without blocking (k_g < block_factor for
  /// block_time) or failing? A set-point that finishes earlier counts as feasible; a tracking
  /// task samples the reference preview from the current time on. At most release_horizon / T
  /// cascade steps, guard factors and RK4 steps of the model; noexcept, no allocation.
  bool rollout_feasible(const ReferenceSample<Scalar>& goal, const Posture<Scalar>& q_N,
                        const Eigen::Ref<const Joints>& beta) noexcept {
    const Vehicle<Scalar, N>& model = controller_.model();
    const int n = model.trailer_count();
    const Scalar T = guard_.control_period;
    probe_.reset();
    probe_state_.head(n) = beta;
    probe_state_[n] = q_N.theta, probe_state_[n + 1] = q_N.x, probe_state_[n + 2] = q_N.y;
    detail::BlockWatch<Scalar> watch;
    const long horizon_steps = long(std::ceil(guard_.release_horizon / T));
    const bool tracking = controller_.params().vfo.task == Task::tracking;
    if (tracking && !preview_) return false;
    if (tracking) preview_->reset();  // rollouts overlap in time: each starts a fresh branch
    for (long k = 0; k < horizon_steps; ++k) {
      const Posture<Scalar> p{probe_state_[n], probe_state_[n + 1], probe_state_[n + 2]};
      const ReferenceSample<Scalar> r = tracking ? preview_->sample(Scalar(steps_ + k) * T) : goal;
      const ControlOutput<Scalar> out = probe_.step(r, p, probe_state_.head(n));
      if (out.status == ControlStatus::goal_reached) return true;
      if (out.status != ControlStatus::ok) return false;
      const GuardedCommand<Scalar> g =
          guard_command(model, probe_state_.head(n), out.command, guard_, filter_);
      if (watch.update(g.factor, true, guard_)) return false;
      rk4_step(model, probe_state_, g.command, T, probe_work_);
    }
    return true;
  }

  /// kappa_p [1/m] of this controller.
  Scalar pull_up_curvature() const noexcept { return pull_up_curvature_; }

  /// One control step (see CascadedVfoController::step); the returned command is guarded.
  /// noexcept, no allocation. report() tells the mode and the guard factor.
  ControlOutput<Scalar> step(const ReferenceSample<Scalar>& reference, const Posture<Scalar>& q_N,
                             const Eigen::Ref<const Joints>& beta) noexcept {
    ControlOutput<Scalar> out = controller_.step(reference, q_N, beta);
    if (out.status == ControlStatus::invalid_input) return out;
    const Vehicle<Scalar, N>& model = controller_.model();

    if (mode_ == GuardMode::pull_up) {
      pull_up_time_ += guard_.control_period;
      if (released(model, reference, beta, q_N) || pull_up_time_ > guard_.max_pull_up_time) {
        if (pull_up_time_ > guard_.max_pull_up_time) ++report_.timeouts;
        mode_ = GuardMode::resumed;
        watch_ = {};
        // The pull-up may have turned the vehicle by a multiple of 2 pi while theta_a (Eq. 27,
        // continuous) did not: the VFO restarts on the branch of theta_a nearest theta_N, as at
        // t = 0, rather than unwinding those turns.
        controller_.reset();
        out = controller_.step(reference, q_N, beta);
      }
    }

    GuardedCommand<Scalar> g = guard_command(model, beta, out.command, guard_, filter_);
    if (mode_ != GuardMode::pull_up) {
      const bool unfinished = out.status == ControlStatus::ok;
      if (watch_.update(g.factor, guard_.recovery && unfinished, guard_)) {
        mode_ = GuardMode::pull_up;  // from this instant on
        pull_up_time_ = since_check_ = 0;
        ++report_.pull_ups;
      } else if (mode_ != GuardMode::resumed) {
        mode_ = g.factor < 1 ? GuardMode::guarded : GuardMode::task;
      }
    }
    if (mode_ == GuardMode::pull_up) {
      const Velocity<Scalar> nominal = pull_up_command(reference, q_N, beta);
      const ScaledCommand<Scalar> s = scale_command(model.tractor(), nominal);
      out.nominal = nominal;
      out.phi = propagate_from_tractor(model, beta, s.command);
      out.scale = s.scale;
      out.saturated = s.saturated;
      out.status = ControlStatus::ok;
      out.command = s.command;
      g = guard_command(model, beta, out.command, guard_, filter_);
    }
    out.command = g.command;
    out.wheels = wheel_speeds(model.tractor(), out.command);
    ++steps_;
    report_.mode = (mode_ == GuardMode::resumed && g.factor < 1) ? GuardMode::guarded : mode_;
    report_.factor = g.factor;
    report_.limiting_joint = g.limiting_joint;
    return out;
  }

  const GuardReport<Scalar>& report() const noexcept { return report_; }
  const CascadedVfoController<Scalar, N>& controller() const noexcept { return controller_; }
  const Vehicle<Scalar, N>& model() const noexcept { return controller_.model(); }
  const JointGuardParams<Scalar>& guard_params() const noexcept { return guard_; }

  void reset() noexcept {
    controller_.reset();
    mode_ = GuardMode::task;
    watch_ = {};
    pull_up_time_ = since_check_ = 0;
    steps_ = 0;
    report_ = GuardReport<Scalar>{};
  }

 private:
  // Whether the pull-up ends now. With predictive_release, for a set-point or a tracking task
  // with a reference preview: every release_check_interval, a rollout of the guarded VFO from
  // the current state on the model (Eq. 10, RK4 over T) that neither blocks (k_g < block_factor
  // for block_time) nor fails within release_horizon (a set-point may finish earlier); the
  // resumed task then is, on the model, the rollout itself. Otherwise the geometric rule of
  // lined_up.
  bool released(const Vehicle<Scalar, N>& model, const ReferenceSample<Scalar>& reference,
                const Eigen::Ref<const Joints>& beta, const Posture<Scalar>& q_N) noexcept {
    const bool set_point = controller_.params().vfo.task == Task::set_point;
    if (!(guard_.predictive_release && (set_point || preview_)))
      return lined_up(model, reference, beta, q_N);
    since_check_ += guard_.control_period;
    if (since_check_ + guard_.control_period / 2 < guard_.release_check_interval) return false;
    since_check_ = 0;
    return rollout_feasible(reference, q_N, beta);
  }

  // Backward parking: the pull-up targets the goal's approach axis.
  bool approaches_axis() const noexcept {
    const VfoParams<Scalar>& p = controller_.params().vfo;
    return p.task == Task::set_point && p.sigma < 0;
  }

  // The last trailer in the goal's frame: distance ahead of the goal along theta_g, and lateral
  // offset (left positive).
  Eigen::Matrix<Scalar, 2, 1> in_goal_frame(const ReferenceSample<Scalar>& goal,
                                            const Posture<Scalar>& q_N) const noexcept {
    using std::cos;
    using std::sin;
    const Scalar c = cos(goal.posture.theta), s = sin(goal.posture.theta);
    const Scalar dx = q_N.x - goal.posture.x, dy = q_N.y - goal.posture.y;
    return {c * dx + s * dy, -s * dx + c * dy};
  }

  // The pull-up is done when every joint is back within release_fraction of its limit and the
  // chain is placed: for backward parking, the last trailer on the approach axis
  // (approach_distance ahead, within approach_offset of it) and facing theta_g within
  // pull_up_alignment; otherwise facing the VFO's auxiliary orientation theta_a within it.
  bool lined_up(const Vehicle<Scalar, N>& model, const ReferenceSample<Scalar>& reference,
                const Eigen::Ref<const Joints>& beta, const Posture<Scalar>& q_N) const noexcept {
    using std::abs;
    for (int i = 0; i < model.trailer_count(); ++i)
      if (abs(beta[i]) > guard_.release_fraction * model.joint_limits()[i]) return false;
    if (approaches_axis()) {
      const Eigen::Matrix<Scalar, 2, 1> p = in_goal_frame(reference, q_N);
      return p[0] >= guard_.approach_distance * chain_length_ &&
             abs(p[1]) <= guard_.approach_offset * chain_length_ &&
             abs(wrap_to_pi(reference.posture.theta - q_N.theta)) <= guard_.pull_up_alignment;
    }
    return abs(wrap_to_pi(controller_.memory().theta_a - q_N.theta)) <= guard_.pull_up_alignment;
  }

  // Pull-up law: forward at v_p = pull_up_speed, steering the tractor's heading theta_0 towards a
  // heading psi with omega_0 = clip((g v_p / L_1) F(psi - theta_0), -kappa_p v_p, kappa_p v_p).
  // Driving forward, the trailers line up behind the tractor (theta_N -> theta_0).
  //   Backward parking: psi = theta_g - atan(e / l), e the last trailer's lateral offset from the
  //   approach axis and l the chain length (a look-ahead of one chain, slow enough for the lag of
  //   the trailers): the chain settles on the axis, heading theta_g, and the VFO backs in along
  //   it with little turning.
  //   Otherwise: psi = theta_a, the heading the VFO wants the last trailer to have, so that the
  //   task resumes with a straight chain that already faces it.
  Velocity<Scalar> pull_up_command(const ReferenceSample<Scalar>& reference,
                                   const Posture<Scalar>& q_N,
                                   const Eigen::Ref<const Joints>& beta) const noexcept {
    using std::atan;
    const Scalar theta_0 = q_N.theta + beta.sum();
    Scalar psi = controller_.memory().theta_a;
    if (approaches_axis())
      psi = reference.posture.theta - atan(in_goal_frame(reference, q_N)[1] / chain_length_);
    const Scalar v = guard_.pull_up_speed;
    const Scalar gain = guard_.pull_up_gain * v / controller_.model().lengths()[0];
    const Scalar cap = pull_up_curvature_ * v;
    return {std::clamp(gain * wrap_to_pi(psi - theta_0), -cap, cap), v};
  }

  CascadedVfoController<Scalar, N> controller_;
  JointGuardParams<Scalar> guard_;
  GuardMode mode_{GuardMode::task};
  detail::BlockWatch<Scalar> watch_;
  Scalar pull_up_time_{0};
  GuardReport<Scalar> report_;
  Scalar since_check_{0};
  long steps_{0};  // steps so far: the current one is at t = steps_ T, as the loop samples it
  std::optional<ReferenceSampler<Scalar>> preview_;
  Scalar chain_length_{0};                  // sum of L_i + |L_hi| [m]
  Scalar pull_up_curvature_{0};             // kappa_p [1/m]
  CascadedVfoController<Scalar, N> probe_;  // the rollout's controller
  StateVector<Scalar, N> probe_state_;
  Rk4Workspace<Scalar, N> probe_work_;
  JointFilter<Scalar, N> filter_;  // law filter's workspace
};

}  // namespace ntrailer
