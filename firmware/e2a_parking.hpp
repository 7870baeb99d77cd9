// The closed-loop E2A parking (scenarios/e2a.yaml: backward perpendicular parking of three
// trailers, L_h = +0.048 m, to (0, -0.7, 0)) with N = 3 fixed, for any scalar type, built from
// the header-only core only. The firmware runs it in float on the Cortex-M4F; the host runs the
// very same code in float as the reference the firmware is compared with.
//
// The loop is simulate_closed_loop's (simulation.hpp), written out so that the control step, the
// plant's RK4 substeps and the trig floor of each instant can be bracketed by the hooks that
// count instructions on the microcontroller.
#pragma once

#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/reference_sample.hpp>
#include <ntrailer/core/simulation.hpp>
#include <ntrailer/core/vehicle.hpp>

#include <array>
#include <cmath>
#include <optional>

namespace ntrailer::firmware {

inline constexpr int kTrailers = 3;

/// scenarios/e2a.yaml, value by value (the host reference checks them against the file).
template <typename Scalar>
struct E2a {
  static constexpr Scalar wheel_radius = Scalar(0.0293), wheel_base = Scalar(0.15),
                          max_wheel_speed = Scalar(6.0);
  static constexpr Scalar length = Scalar(0.229), hitch_offset = Scalar(0.048);
  static constexpr Scalar k_a = Scalar(2.0), k_p = Scalar(1.0), eta = Scalar(0.8),
                          sigma = Scalar(-1), epsilon = Scalar(0.01),
                          w = Scalar(0.0316227766016838), delta = Scalar(0.02);
  static constexpr Scalar ref_theta = Scalar(0), ref_x = Scalar(-0.7), ref_y = Scalar(0);
  static constexpr Scalar theta0 = Scalar(0.5), x0 = Scalar(0.3), y0 = Scalar(0.4);
  static constexpr Scalar duration = Scalar(40), control_period = Scalar(0.01);
  static constexpr int substeps = 10;
};

/// What a run ends with.
template <typename Scalar>
struct E2aResult {
  StateVector<Scalar, kTrailers> q;  ///< final q = [beta_1..3, theta_N, x_N, y_N]
  long instants{0};                  ///< control steps taken (K + 1)
  long goal_instant{-1};             ///< first k with status goal_reached, -1 if none
  long not_ok{0};                    ///< instants with invalid_input or numerical_failure
  Scalar final_error_norm{0};        ///< ||W e|| at the last instant
  bool valid{false};                 ///< the parameters passed their checks
};

/// The trig floor of one control step (N + 1 sine-cosine pairs, one atan2, one sqrt) on that
/// step's inputs, as bench/bench_common.hpp measures it on the host.
template <typename Scalar>
Scalar trig_floor(const Scalar* angles, int count, Scalar y, Scalar x) noexcept {
  using std::atan2;
  using std::cos;
  using std::sin;
  using std::sqrt;
  Scalar acc = atan2(y, x) + sqrt(x * x + y * y);
  for (int i = 0; i < count; ++i) acc += cos(angles[i]) * sin(angles[i]);
  return acc;
}

/// Hooks that do nothing (the host). The firmware's hooks (support.hpp) bracket each piece of work
/// with marker calls and compiler barriers, and take the piece's results (`keep`) before its end
/// marker, so that no computation moves out of (or into) the bracket it is counted in; the as_*
/// hooks, called after a bracket, file it under a class found once its work was done.
struct NoHooks {
  void step_begin() noexcept {}
  void floor_begin() noexcept {}
  void plant_begin() noexcept {}
  void plain_begin() noexcept {}
  template <typename Scalar>
  void keep(Scalar) noexcept {}
  void opaque(const void*) noexcept {}
  void end() noexcept {}
  void end_idle() noexcept {}
  void as_limited() noexcept {}
  void as_pull_up() noexcept {}
  void as_idle() noexcept {}
};

/// Runs E2A in closed loop; `hooks` brackets each control step, its trig floor and each period's
/// RK4 substeps (begin ... end; end_idle for a step that found the goal reached and so computed
/// no command). Noexcept, no allocation.
template <typename Scalar, typename Hooks>
E2aResult<Scalar> run_e2a(Hooks& hooks) noexcept {
  using P = E2a<Scalar>;
  E2aResult<Scalar> result;
  const TractorParams<Scalar> tractor{P::wheel_radius, P::wheel_base, P::max_wheel_speed};
  std::array<TrailerParams<Scalar>, kTrailers> trailers;
  trailers.fill({P::length, P::hitch_offset});
  const std::optional<Vehicle<Scalar, kTrailers>> vehicle =
      Vehicle<Scalar, kTrailers>::create(tractor, trailers);
  ControllerParams<Scalar> params;
  params.vfo.task = Task::set_point;
  params.vfo.k_a = P::k_a;
  params.vfo.k_p = P::k_p;
  params.vfo.eta = P::eta;
  params.vfo.sigma = P::sigma;
  params.vfo.epsilon = P::epsilon;
  params.w = P::w;
  params.delta = P::delta;
  const SimulationParams<Scalar> sim{P::duration, P::control_period, P::substeps};
  if (!vehicle || !check_controller(params) || !check_simulation(sim)) return result;
  result.valid = true;

  CascadedVfoController<Scalar, kTrailers> controller(*vehicle, params);
  SetPointSampler<Scalar> reference(SetPoint<Scalar>{{P::ref_theta, P::ref_x, P::ref_y}});
  StateVector<Scalar, kTrailers>& q = result.q;
  q << 0, 0, 0, P::theta0, P::x0, P::y0;
  Rk4Workspace<Scalar, kTrailers> work(kTrailers);
  const long periods = sim.periods();
  const Scalar h = sim.control_period / Scalar(sim.substeps);
  for (long k = 0; k <= periods; ++k) {
    const Scalar t = Scalar(k) * sim.control_period;
    const ReferenceSample<Scalar> ref = reference.sample(t);
    // Perfect sensing, as in simulate_closed_loop. The posture estimator (core/estimation.hpp)
    // goes here: its update from the measured joint angles and odometry gives q_N, in its own
    // bracket (hooks.*_begin / end) so that its instructions are counted apart.
    const Posture<Scalar> q_N{q[kTrailers], q[kTrailers + 1], q[kTrailers + 2]};

    hooks.step_begin();
    hooks.opaque(&ref);
    hooks.opaque(&q_N);
    hooks.opaque(q.data());
    const ControlOutput<Scalar> control = controller.step(ref, q_N, q.template head<kTrailers>());
    hooks.keep(control.command[0]);
    hooks.keep(control.command[1]);
    if (control.status == ControlStatus::goal_reached)
      hooks.end_idle();
    else
      hooks.end();

    // The floor on this instant's own inputs: beta_1..beta_N, theta_N, and h* for atan2.
    const Scalar angles[kTrailers + 1] = {q[0], q[1], q[2], q[kTrailers]};
    hooks.floor_begin();
    hooks.opaque(angles);
    hooks.opaque(&control);
    hooks.keep(trig_floor(angles, kTrailers + 1, control.error[2], control.error[1]));
    hooks.end();

    ++result.instants;
    if (control.status == ControlStatus::goal_reached && result.goal_instant < 0)
      result.goal_instant = k;
    if (control.status == ControlStatus::invalid_input ||
        control.status == ControlStatus::numerical_failure)
      ++result.not_ok;
    result.final_error_norm = control.weighted_error_norm;
    if (k == periods) break;
    hooks.plant_begin();
    hooks.opaque(q.data());
    for (int s = 0; s < sim.substeps; ++s) rk4_step(*vehicle, q, control.command, h, work);
    hooks.keep(q[kTrailers + 2]);
    hooks.end();
  }
  return result;
}

/// The same run through the library's own simulate_closed_loop (no hooks): its final state must
/// equal run_e2a's bit for bit, which shows the loop above is the library's.
template <typename Scalar>
StateVector<Scalar, kTrailers> run_e2a_library() noexcept {
  using P = E2a<Scalar>;
  const TractorParams<Scalar> tractor{P::wheel_radius, P::wheel_base, P::max_wheel_speed};
  std::array<TrailerParams<Scalar>, kTrailers> trailers;
  trailers.fill({P::length, P::hitch_offset});
  const Vehicle<Scalar, kTrailers> vehicle = *Vehicle<Scalar, kTrailers>::create(tractor, trailers);
  ControllerParams<Scalar> params;
  params.vfo.task = Task::set_point;
  params.vfo.k_a = P::k_a;
  params.vfo.k_p = P::k_p;
  params.vfo.eta = P::eta;
  params.vfo.sigma = P::sigma;
  params.vfo.epsilon = P::epsilon;
  params.w = P::w;
  params.delta = P::delta;
  CascadedVfoController<Scalar, kTrailers> controller(vehicle, params);
  SetPointSampler<Scalar> reference(SetPoint<Scalar>{{P::ref_theta, P::ref_x, P::ref_y}});
  StateVector<Scalar, kTrailers> q;
  q << 0, 0, 0, P::theta0, P::x0, P::y0;
  simulate_closed_loop(vehicle, controller, reference,
                       SimulationParams<Scalar>{P::duration, P::control_period, P::substeps}, q,
                       [](const SimulationSample<Scalar, kTrailers>&) {});
  return q;
}

}  // namespace ntrailer::firmware
