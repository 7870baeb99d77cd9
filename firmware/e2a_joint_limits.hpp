// The closed-loop E2A parking with joint limits (scenarios/e2a-joint-limits.yaml: E2A's vehicle,
// controller and start, every |beta_i| <= 0.6 rad, 80 s, the joint guard with its pull-up
// recovery, include/ntrailer/guard/joint_guard.hpp) with N = 3 fixed, for any scalar type. The
// firmware's second image runs it in float on the Cortex-M4F; the host runs the very same code in
// float as its reference. Without the guard the paper's controller drives beta_1 to 1.54 rad here;
// the guard stops it at the limit, the pull-up lines the chain up, and the parking then completes.
//
// The loop is simulate_closed_loop's (simulation.hpp) around JointLimitedController, written out
// like run_e2a's (e2a_parking.hpp) so that each guarded step, its trig floor, each period's RK4
// substeps, and the plain cascade's step on the same inputs can be bracketed by the hooks that
// count instructions on the microcontroller.
#pragma once

#include "e2a_parking.hpp"

#include <ntrailer/guard/joint_guard.hpp>

#include <algorithm>
#include <cmath>

namespace ntrailer::firmware {

/// scenarios/e2a-joint-limits.yaml where it differs from E2A (the host reference checks every
/// value against the file); the guard takes JointGuardParams' defaults, as the file does.
template <typename Scalar>
struct E2aJointLimits {
  static constexpr Scalar joint_limit = Scalar(0.6);
  static constexpr Scalar duration = Scalar(80);
};

/// What a guarded run ends with, beyond E2aResult.
template <typename Scalar>
struct E2aGuardedResult {
  E2aResult<Scalar> run;
  int pull_ups{0};                    ///< pull-ups started
  int timeouts{0};                    ///< pull-ups that gave up after max_pull_up_time
  long first_pull_up{-1};             ///< first instant in pull-up mode, -1 if none
  long resumed{-1};                   ///< first instant back on the task after it, -1 if none
  long mode_instants[4]{0, 0, 0, 0};  ///< instants per GuardMode (task, guarded, pull_up, resumed)
  long limited_instants{0};           ///< instants whose step evaluated the guard's bound in full
  Scalar max_abs_beta[kTrailers]{0, 0, 0};  ///< max over the instants of |beta_i| [rad]
};

/// The run's parameters, as the scenario loader makes them from the file.
template <typename Scalar>
struct E2aGuardedSetup {
  std::optional<Vehicle<Scalar, kTrailers>> vehicle;
  ControllerParams<Scalar> params;
  JointGuardParams<Scalar> guard;
  SimulationParams<Scalar> sim;
  bool valid{false};
};

template <typename Scalar>
E2aGuardedSetup<Scalar> e2a_guarded_setup() noexcept {
  using P = E2a<Scalar>;
  using J = E2aJointLimits<Scalar>;
  E2aGuardedSetup<Scalar> s;
  const TractorParams<Scalar> tractor{P::wheel_radius, P::wheel_base, P::max_wheel_speed};
  std::array<TrailerParams<Scalar>, kTrailers> trailers;
  trailers.fill({P::length, P::hitch_offset, J::joint_limit});
  s.vehicle = Vehicle<Scalar, kTrailers>::create(tractor, trailers);
  s.params.vfo.task = Task::set_point;
  s.params.vfo.k_a = P::k_a;
  s.params.vfo.k_p = P::k_p;
  s.params.vfo.eta = P::eta;
  s.params.vfo.sigma = P::sigma;
  s.params.vfo.epsilon = P::epsilon;
  s.params.w = P::w;
  s.params.delta = P::delta;
  s.sim = SimulationParams<Scalar>{J::duration, P::control_period, P::substeps};
  // The loader's rule (scenario.cpp): the guard's period is the control period.
  s.guard.control_period = s.sim.control_period;
  s.valid = s.vehicle && check_controller(s.params) && check_simulation(s.sim) &&
            check_joint_guard(s.guard);
  return s;
}

/// Runs E2A with joint limits in closed loop. `hooks` brackets each guarded step (filed as
/// limits far, as_limited when it evaluated the guard's bound in full, as_pull_up when it was in
/// or left the pull-up, whose release rollouts it then contains, and as_idle at the goal), the
/// plain cascade's step on the same inputs (a controller of its own, filed the same way), the
/// trig floor and each period's RK4 substeps. Noexcept, no allocation.
template <typename Scalar, typename Hooks>
E2aGuardedResult<Scalar> run_e2a_joint_limits(Hooks& hooks) noexcept {
  using P = E2a<Scalar>;
  E2aGuardedResult<Scalar> result;
  const E2aGuardedSetup<Scalar> setup = e2a_guarded_setup<Scalar>();
  if (!setup.valid) return result;
  result.run.valid = true;
  const Vehicle<Scalar, kTrailers>& vehicle = *setup.vehicle;
  const SimulationParams<Scalar>& sim = setup.sim;

  JointLimitedController<Scalar, kTrailers> controller(vehicle, setup.params, setup.guard);
  CascadedVfoController<Scalar, kTrailers> plain(vehicle, setup.params);
  SetPointSampler<Scalar> reference(SetPoint<Scalar>{{P::ref_theta, P::ref_x, P::ref_y}});
  StateVector<Scalar, kTrailers>& q = result.run.q;
  q << 0, 0, 0, P::theta0, P::x0, P::y0;
  Rk4Workspace<Scalar, kTrailers> work(kTrailers);
  const long periods = sim.periods();
  const Scalar h = sim.control_period / Scalar(sim.substeps);
  bool was_pull_up = false;
  for (long k = 0; k <= periods; ++k) {
    const Scalar t = Scalar(k) * sim.control_period;
    const ReferenceSample<Scalar> ref = reference.sample(t);
    const Posture<Scalar> q_N{q[kTrailers], q[kTrailers + 1], q[kTrailers + 2]};

    hooks.step_begin();
    hooks.opaque(&ref);
    hooks.opaque(&q_N);
    hooks.opaque(q.data());
    const ControlOutput<Scalar> control = controller.step(ref, q_N, q.template head<kTrailers>());
    hooks.keep(control.command[0]);
    hooks.keep(control.command[1]);
    hooks.end();

    // The step's class, outside its bracket. Off the pull-up, k_g = 1 leaves the command as the
    // guard saw it, so joint_guard_inactive on it is the very test the step made.
    const GuardReport<Scalar>& report = controller.report();
    const bool pull_up = was_pull_up || report.mode == GuardMode::pull_up;
    const bool idle = control.status == ControlStatus::goal_reached;
    const bool limited =
        report.factor < 1 ||
        !joint_guard_inactive(vehicle, q.template head<kTrailers>(), control.command,
                              setup.guard.control_period, setup.guard.reserve);
    const auto file = [&] {
      if (pull_up)
        hooks.as_pull_up();
      else if (idle)
        hooks.as_idle();
      else if (limited)
        hooks.as_limited();
    };
    file();
    // The plain cascade on the same inputs; it restarts where the guarded one's does (resuming
    // after a pull-up resets the VFO), so that both follow the same branch of theta_a.
    if (was_pull_up && report.mode != GuardMode::pull_up) plain.reset();
    hooks.plain_begin();
    hooks.opaque(&ref);
    hooks.opaque(&q_N);
    hooks.opaque(q.data());
    const ControlOutput<Scalar> plain_control = plain.step(ref, q_N, q.template head<kTrailers>());
    hooks.keep(plain_control.command[0]);
    hooks.keep(plain_control.command[1]);
    hooks.end();
    file();

    // The floor on this instant's own inputs: beta_1..beta_N, theta_N, and h* for atan2.
    const Scalar angles[kTrailers + 1] = {q[0], q[1], q[2], q[kTrailers]};
    hooks.floor_begin();
    hooks.opaque(angles);
    hooks.opaque(&control);
    hooks.keep(trig_floor(angles, kTrailers + 1, control.error[2], control.error[1]));
    hooks.end();

    using std::abs;
    for (int i = 0; i < kTrailers; ++i)
      result.max_abs_beta[i] = std::max(result.max_abs_beta[i], Scalar(abs(q[i])));
    ++result.mode_instants[int(report.mode)];
    result.limited_instants += !pull_up && limited;
    if (report.mode == GuardMode::pull_up && result.first_pull_up < 0) result.first_pull_up = k;
    if (was_pull_up && report.mode != GuardMode::pull_up && result.resumed < 0) result.resumed = k;
    was_pull_up = report.mode == GuardMode::pull_up;
    result.pull_ups = report.pull_ups;
    result.timeouts = report.timeouts;

    ++result.run.instants;
    if (idle && result.run.goal_instant < 0) result.run.goal_instant = k;
    if (control.status == ControlStatus::invalid_input ||
        control.status == ControlStatus::numerical_failure)
      ++result.run.not_ok;
    result.run.final_error_norm = control.weighted_error_norm;
    if (k == periods) break;
    hooks.plant_begin();
    hooks.opaque(q.data());
    for (int s = 0; s < sim.substeps; ++s) rk4_step(vehicle, q, control.command, h, work);
    hooks.keep(q[kTrailers + 2]);
    hooks.end();
  }
  return result;
}

/// The same run through the library's own simulate_closed_loop (no hooks): its final state must
/// equal run_e2a_joint_limits's bit for bit, which shows the loop above is the library's.
template <typename Scalar>
StateVector<Scalar, kTrailers> run_e2a_joint_limits_library() noexcept {
  using P = E2a<Scalar>;
  const E2aGuardedSetup<Scalar> setup = e2a_guarded_setup<Scalar>();
  StateVector<Scalar, kTrailers> q;
  q << 0, 0, 0, P::theta0, P::x0, P::y0;
  if (!setup.valid) return q;
  JointLimitedController<Scalar, kTrailers> controller(*setup.vehicle, setup.params, setup.guard);
  SetPointSampler<Scalar> reference(SetPoint<Scalar>{{P::ref_theta, P::ref_x, P::ref_y}});
  simulate_closed_loop(*setup.vehicle, controller, reference, setup.sim, q,
                       [](const SimulationSample<Scalar, kTrailers>&) {});
  return q;
}

}  // namespace ntrailer::firmware
