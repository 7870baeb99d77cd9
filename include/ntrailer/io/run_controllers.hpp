// The controllers a scenario run is made of, each a loop controller (core/loop_controller.hpp)
// with one step type, RunStep, so that run_scenario drives every task and reference kind through
// the same loop (simulate_closed_loop or simulate_testbed) and logs it with one RunRecorder:
//   CascadeLoopController         the cascaded VFO controller and its reference (set-point or
//                                 trajectory), the paper's loop;
//   GuardedCascadeLoopController  the same inside the joint guard with pull-up recovery
//                                 (JointLimitedController), with the reference as its preview;
//   PathLoopController            the PathFollower (waypoint path with cusps), optionally inside
//                                 the joint guard: its command is scaled by k_g
//                                 (joint_guard_factor) exactly as JointLimitedController scales
//                                 the cascade's; no pull-up (see check_path_guard).
//   NmpcLoopController            the NMPC (controller.type nmpc) on a TimedReference: its joint
//                                 limits are constraints of its problem (no guard); fills
//                                 RunStep::solver;
//   LqrLoopController, PurePursuitLoopController
//                                 the LQR and pure pursuit on a TimedReference, with joint limits
//                                 inside the guard's factor k_g as PathLoopController (no
//                                 pull-up).
// Every controller has the same two calls,
//   RunStep step(double t, const Posture<double>& q_N,
//                const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept;
//   const Vehicle<double>& model() const noexcept;
// reporting what it adds per instant in a member of RunStep of its own. On a path the comparators
// report the timed path's segment in RunStep::path (mode tracking or settling in a dwell).
// Constructors allocate and throw InvalidParameter; step() is noexcept, allocates nothing and is
// not virtual.
#pragma once

#include <ntrailer/compare/lqr.hpp>
#include <ntrailer/compare/nmpc.hpp>
#include <ntrailer/compare/params.hpp>
#include <ntrailer/compare/pure_pursuit.hpp>
#include <ntrailer/compare/timed_reference.hpp>
#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/loop_controller.hpp>
#include <ntrailer/guard/joint_guard.hpp>
#include <ntrailer/path/path_follower.hpp>
#include <ntrailer/reference/reference.hpp>

#include <Eigen/Core>

#include <memory>
#include <optional>

namespace ntrailer {

/// What a path follower reports at an instant besides its ControlOutput.
struct PathReport {
  FollowerMode mode{FollowerMode::unconfigured};
  int segment{-1};     ///< 0-based
  double sigma{0};     ///< the strategy in use
  double distance{0};  ///< reference arc length behind, s_r [m]
  Guidance guidance{Guidance::last_trailer};
  int cusps_passed{0};   ///< so far
  int cusp_timeouts{0};  ///< so far
  bool goal_reached{false};
};

/// One instant of a run's controller: LoopStep's members plus what each ingredient reports
/// (set exactly when the controller has that ingredient).
struct RunStep {
  ControlOutput<double> control;             ///< the command applied over the next period
  ReferenceSample<double> reference;         ///< the reference it was computed for
  std::optional<PathReport> path;            ///< path runs
  std::optional<GuardReport<double>> guard;  ///< runs with joint limits: k_g, mode, pull-ups
  std::optional<SolverReport> solver;        ///< controller.type nmpc: the solve's outcome
};

/// The cascaded VFO controller and its reference sampler.
class CascadeLoopController {
 public:
  /// Throws InvalidParameter on bad parameters.
  CascadeLoopController(const Vehicle<double>& model, const ControllerParams<double>& params,
                        const Reference<double>& reference);
  RunStep step(double t, const Posture<double>& q_N,
               const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept;
  const Vehicle<double>& model() const noexcept { return controller_.model(); }

 private:
  CascadedVfoController<double> controller_;
  ReferenceSampler<double> reference_;
};

/// The joint-limited controller (guard and pull-up) and its reference sampler, which is also its
/// preview for the release rollouts. Steps must come every guard.control_period from t = 0.
class GuardedCascadeLoopController {
 public:
  /// Throws InvalidParameter on bad parameters.
  GuardedCascadeLoopController(const Vehicle<double>& model, const ControllerParams<double>& params,
                               const JointGuardParams<double>& guard,
                               const Reference<double>& reference);
  RunStep step(double t, const Posture<double>& q_N,
               const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept;
  const Vehicle<double>& model() const noexcept { return controller_.model(); }

 private:
  JointLimitedController<double> controller_;
  ReferenceSampler<double> reference_;
};

/// Checks that the joint guard can wrap a path follower: the pull-up recovery resumes one task
/// (a set-point or one trajectory) and a path has several (its segments, cusps and goal), so
/// `recovery` must be off; the guard itself (k_g) holds the limits on every segment.
CheckResult check_path_guard(const JointGuardParams<double>& guard) noexcept;

/// The PathFollower, started on its plan, optionally inside the joint guard: each command u_0 of
/// the follower (cascade, tractor guidance or set-point at a cusp) becomes k_g u_0 with k_g =
/// joint_guard_factor(model, beta, u_0, control_period, reserve), the rule JointLimitedController
/// applies to the cascade; the segments' references are the guard's preview implicitly, since
/// the bound needs only the command about to be held. With the guard, the model's joint limits
/// are the vehicle's (Vehicle::joint_limits).
class PathLoopController {
 public:
  /// Throws InvalidParameter on bad parameters, and when check_path_guard refuses `guard`.
  PathLoopController(const Vehicle<double>& model, const PathFollowerParams& params,
                     const PathPlan<double>& plan,
                     const std::optional<JointGuardParams<double>>& guard = std::nullopt);
  RunStep step(double t, const Posture<double>& q_N,
               const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept;
  const Vehicle<double>& model() const noexcept { return *follower_.model(); }
  const PathFollower& follower() const noexcept { return follower_; }

 private:
  PathFollower follower_;
  std::optional<JointGuardParams<double>> guard_;
  JointFilter<double> filter_;  // the guard's law filter (its workspace)
};

/// The NMPC on its reference. Copying gives a fresh controller of the same construction (the
/// testbed's twin, copied before the first step): NmpcController itself is not copyable.
class NmpcLoopController {
 public:
  /// Throws InvalidParameter on bad parameters (NmpcController's constructor).
  NmpcLoopController(const Vehicle<double>& model, const NmpcParams& params,
                     const TimedReference& reference, double control_period, double w,
                     double delta);
  NmpcLoopController(const NmpcLoopController& other);
  NmpcLoopController(NmpcLoopController&&) noexcept = default;
  NmpcLoopController& operator=(const NmpcLoopController&) = delete;
  NmpcLoopController& operator=(NmpcLoopController&&) noexcept = default;
  /// noexcept; allocates (Ipopt, see nmpc.hpp).
  RunStep step(double t, const Posture<double>& q_N,
               const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept;
  const Vehicle<double>& model() const noexcept { return controller_.model(); }

 private:
  struct Recipe {
    Vehicle<double> model;
    NmpcParams params;
    TimedReference reference;
    double control_period, w, delta;
  };
  std::shared_ptr<const Recipe> recipe_;
  NmpcController controller_;
};

/// A comparator whose step returns LoopStep (LqrController, PurePursuitController) on its timed
/// reference, optionally inside the joint guard's factor (as PathLoopController: k_g u_0, no
/// pull-up; the loader refuses controller.joint_guard.recovery with these types).
template <class C>
class ComparatorLoopController {
 public:
  ComparatorLoopController(C controller, const TimedReference& reference,
                           const std::optional<JointGuardParams<double>>& guard)
      : controller_(std::move(controller)),
        reference_(reference),
        guard_(guard),
        filter_(controller_.model().trailer_count()) {}
  /// noexcept, no allocation.
  RunStep step(double t, const Posture<double>& q_N,
               const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept;
  const Vehicle<double>& model() const noexcept { return controller_.model(); }

 private:
  C controller_;
  TimedReference reference_;
  std::optional<JointGuardParams<double>> guard_;
  JointFilter<double> filter_;  // the guard's law filter (its workspace)
};
using LqrLoopController = ComparatorLoopController<LqrController>;
using PurePursuitLoopController = ComparatorLoopController<PurePursuitController>;
extern template class ComparatorLoopController<LqrController>;
extern template class ComparatorLoopController<PurePursuitController>;

}  // namespace ntrailer
