#include <ntrailer/io/run_controllers.hpp>

#include <ntrailer/core/scaling.hpp>

namespace ntrailer {

CascadeLoopController::CascadeLoopController(const Vehicle<double>& model,
                                             const ControllerParams<double>& params,
                                             const Reference<double>& reference)
    : controller_(model, params), reference_(reference, params.vfo.sigma) {}

RunStep CascadeLoopController::step(double t, const Posture<double>& q_N,
                                    const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept {
  RunStep out;
  out.reference = reference_.sample(t);
  out.control = controller_.step(out.reference, q_N, beta);
  return out;
}

GuardedCascadeLoopController::GuardedCascadeLoopController(const Vehicle<double>& model,
                                                           const ControllerParams<double>& params,
                                                           const JointGuardParams<double>& guard,
                                                           const Reference<double>& reference)
    : controller_(model, params, guard), reference_(reference, params.vfo.sigma) {
  controller_.set_reference_preview(reference_);
}

RunStep GuardedCascadeLoopController::step(double t, const Posture<double>& q_N,
                                           const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept {
  RunStep out;
  out.reference = reference_.sample(t);
  out.control = controller_.step(out.reference, q_N, beta);
  out.guard = controller_.report();
  return out;
}

CheckResult check_path_guard(const JointGuardParams<double>& guard) noexcept {
  if (guard.recovery)
    return CheckResult::fail("joint_guard", -1, "recovery", 1.0,
                             "must be false with a path (the pull-up resumes a single task)");
  return check_joint_guard(guard);
}

PathLoopController::PathLoopController(const Vehicle<double>& model,
                                       const PathFollowerParams& params,
                                       const PathPlan<double>& plan,
                                       const std::optional<JointGuardParams<double>>& guard)
    : follower_(model, params), guard_(guard) {
  if (guard_) {
    if (const CheckResult c = check_path_guard(*guard_); !c) detail::raise(c);
    for (int i = 0; i < model.trailer_count(); ++i)
      if (!(guard_->reserve < model.joint_limits()[i]))
        detail::raise(CheckResult::fail("joint_guard", i, "reserve", guard_->reserve,
                                        "must be below every joint limit"));
  }
  follower_.set_plan(plan);
  follower_.activate();
}

RunStep PathLoopController::step(double t, const Posture<double>& q_N,
                                 const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept {
  const PathStep s = follower_.step(t, q_N, beta);
  RunStep out;
  out.control = s.control;
  out.reference = s.reference;
  const Progress p = follower_.progress();
  out.path = PathReport{s.mode,     s.segment,      s.sigma,         s.distance,
                        s.guidance, p.cusps_passed, p.cusp_timeouts, p.goal_reached};
  if (guard_) {
    // As JointLimitedController without recovery: k_g u_0 held over the period.
    GuardReport<double> g;
    if (out.control.status != ControlStatus::invalid_input) {
      const Vehicle<double>& m = *follower_.model();
      const JointGuardFactor<double> f =
          guard_->guard ? joint_guard_factor(m, beta, out.control.command, guard_->control_period,
                                             guard_->reserve)
                        : JointGuardFactor<double>{};
      out.control.command = f.factor * out.control.command;
      out.control.wheels = wheel_speeds(m.tractor(), out.control.command);
      g.factor = f.factor;
      g.limiting_joint = f.limiting_joint;
      g.mode = f.factor < 1 ? GuardMode::guarded : GuardMode::task;
    }
    out.guard = g;
  }
  return out;
}

}  // namespace ntrailer
