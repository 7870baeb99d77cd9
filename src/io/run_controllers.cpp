#include <ntrailer/io/run_controllers.hpp>

#include <ntrailer/core/scaling.hpp>

namespace ntrailer {

namespace {

// As JointLimitedController without recovery: k_g u_0 (law scale) or the filtered command (law
// filter) held over the period.
GuardReport<double> apply_guard(const Vehicle<double>& m, const JointGuardParams<double>& guard,
                                const Eigen::Ref<const Eigen::VectorXd>& beta,
                                ControlOutput<double>& control,
                                JointFilter<double>& filter) noexcept {
  GuardReport<double> g;
  if (control.status == ControlStatus::invalid_input) return g;
  JointGuardFactor<double> f;
  if (guard.guard && guard.law == JointGuardLaw::filter) {
    const GuardedCommand<double> c = guard_command(m, beta, control.command, guard, filter);
    control.command = c.command;
    f = {c.factor, c.limiting_joint};
  } else {
    f = guard.guard
            ? joint_guard_factor(m, beta, control.command, guard.control_period, guard.reserve)
            : JointGuardFactor<double>{};
    control.command = f.factor * control.command;
  }
  control.wheels = wheel_speeds(m.tractor(), control.command);
  g.factor = f.factor;
  g.limiting_joint = f.limiting_joint;
  g.mode = f.factor < 1 ? GuardMode::guarded : GuardMode::task;
  return g;
}

// A comparator on a timed path: the segment in progress, settling in its dwell, the goal once
// the stop rule holds after the last segment's end.
std::optional<PathReport> timed_path_report(const TimedReference& r, double t,
                                            const ControlOutput<double>& c) noexcept {
  if (!r.is_path()) return std::nullopt;
  PathReport p;
  p.segment = r.segment_at(t);
  p.sigma = r.sigma_at(t);
  p.cusps_passed = p.segment;
  p.goal_reached = c.status == ControlStatus::goal_reached && t >= r.end_time();
  p.mode = p.goal_reached  ? FollowerMode::goal_reached
           : r.dwelling(t) ? FollowerMode::settling
                           : FollowerMode::tracking;
  return p;
}

}  // namespace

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
    : follower_(model, params), guard_(guard), filter_(model.trailer_count()) {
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
  if (guard_) out.guard = apply_guard(*follower_.model(), *guard_, beta, out.control, filter_);
  return out;
}

NmpcLoopController::NmpcLoopController(const Vehicle<double>& model, const NmpcParams& params,
                                       const TimedReference& reference, double control_period,
                                       double w, double delta)
    : recipe_(std::make_shared<const Recipe>(
          Recipe{model, params, reference, control_period, w, delta})),
      controller_(model, params, reference, control_period, w, delta) {}

NmpcLoopController::NmpcLoopController(const NmpcLoopController& other)
    : recipe_(other.recipe_),
      controller_(recipe_->model, recipe_->params, recipe_->reference, recipe_->control_period,
                  recipe_->w, recipe_->delta) {}

RunStep NmpcLoopController::step(double t, const Posture<double>& q_N,
                                 const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept {
  const NmpcStep s = controller_.step(t, q_N, beta);
  RunStep out;
  out.control = s.control;
  out.reference = s.reference;
  out.solver = s.solver;
  out.path = timed_path_report(recipe_->reference, t, out.control);
  return out;
}

template <class C>
RunStep ComparatorLoopController<C>::step(double t, const Posture<double>& q_N,
                                          const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept {
  const LoopStep<double> s = controller_.step(t, q_N, beta);
  RunStep out;
  out.control = s.control;
  out.reference = s.reference;
  if (guard_) out.guard = apply_guard(controller_.model(), *guard_, beta, out.control, filter_);
  out.path = timed_path_report(reference_, t, out.control);
  return out;
}

template class ComparatorLoopController<LqrController>;
template class ComparatorLoopController<PurePursuitController>;

}  // namespace ntrailer
