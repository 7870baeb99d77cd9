// Closed-loop simulation: the controller runs every control period T_p and its command is held
// (zero-order hold) while the true vehicle is integrated by RK4 with `substeps` steps per period.
// Header-only and allocation-free after setup, so that it also runs on a microcontroller.
#pragma once

#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/check.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/loop_controller.hpp>
#include <ntrailer/core/reference_sample.hpp>

#include <algorithm>
#include <cmath>

namespace ntrailer {

/// Timing of a closed-loop run.
template <typename Scalar>
struct SimulationParams {
  Scalar duration{Scalar(40)};          ///< [s] > 0; instants t_k = k T_p for k = 0..K
  Scalar control_period{Scalar(0.01)};  ///< T_p [s] > 0, duration an integer multiple of it
  int substeps{10};                     ///< RK4 steps per control period, >= 1

  /// K: the number of control periods, round(duration / T_p).
  long periods() const noexcept { return std::lround(duration / control_period); }
};

/// Checks duration > 0, T_p > 0 (both finite), substeps >= 1 and duration = K T_p (to 1e-6 T_p, or
/// to Scalar's rounding of K when that is coarser).
template <typename Scalar>
CheckResult check_simulation(const SimulationParams<Scalar>& s) noexcept {
  using std::isfinite;
  if (!isfinite(s.control_period) || !(s.control_period > 0))
    return CheckResult::fail("simulation", -1, "control_period", double(s.control_period),
                             "must be a finite number > 0");
  if (!isfinite(s.duration) || !(s.duration > 0))
    return CheckResult::fail("simulation", -1, "duration", double(s.duration),
                             "must be a finite number > 0");
  if (s.substeps < 1)
    return CheckResult::fail("simulation", -1, "substeps", double(s.substeps), "must be >= 1");
  const double k = double(s.duration) / double(s.control_period);
  // 1e-6 periods, or the rounding of duration and T_p themselves where Scalar is coarser: in
  // float, 40 s / 0.01 s is 4000.00009 periods.
  constexpr double kPeriodTolerance = 1e-6;
  const double tolerance =
      std::max(kPeriodTolerance, 4 * double(Constants<Scalar>::epsilon()) * std::fabs(k));
  if (std::fabs(k - std::round(k)) > tolerance)
    return CheckResult::fail("simulation", -1, "duration", double(s.duration),
                             "must be an integer multiple of control_period");
  return CheckResult::pass();
}

/// What the observer sees at control instant k (t_k = k T_p): the state at t_k, the reference,
/// the command computed at t_k (applied over [t_k, t_k + T_p)) and the last trailer's true
/// velocity under that command (Eq. 11 with the true vehicle).
template <typename Scalar, int N>
struct SimulationSample {
  long k;
  Scalar t;
  const StateVector<Scalar, N>& q;
  const ReferenceSample<Scalar>& reference;
  const ControlOutput<Scalar>& control;
  Velocity<Scalar> last_trailer_velocity;
};

/// Runs the closed loop of a loop controller (loop_controller.hpp) from q (in place: q ends as
/// the final state) and calls observe(const SimulationSample&, const Step&) at every control
/// instant, t = 0 to duration inclusive; Step is what the controller's step returned (the
/// sample's reference and control refer into it). The controller sees the true posture and joint
/// angles (perfect sensing).
template <typename Scalar, int N, typename Controller, typename Observer>
void simulate_closed_loop(const Vehicle<Scalar, N>& plant, Controller& controller,
                          const SimulationParams<Scalar>& sim, StateVector<Scalar, N>& q,
                          Observer&& observe) noexcept {
  const int n = plant.trailer_count();
  const long periods = sim.periods();
  const Scalar h = sim.control_period / Scalar(sim.substeps);
  Rk4Workspace<Scalar, N> work(n);
  for (long k = 0; k <= periods; ++k) {
    const Scalar t = Scalar(k) * sim.control_period;
    const Posture<Scalar> q_N{q[n], q[n + 1], q[n + 2]};
    const auto step = controller.step(t, q_N, q.head(n));
    const ControlOutput<Scalar>& control = step.control;
    // Eq. 10 at t_k under the command is the period's first RK4 stage, and it passes through the
    // last trailer's velocity (Eq. 11): one evaluation for both, the sines and cosines once.
    const Velocity<Scalar> u_N =
        state_derivative_and_last_velocity(plant, q, control.command, work.k1);
    observe(SimulationSample<Scalar, N>{k, t, q, step.reference, control, u_N}, step);
    if (k == periods) break;
    rk4_step_from_first_stage(plant, q, control.command, h, work);
    for (int s = 1; s < sim.substeps; ++s) rk4_step(plant, q, control.command, h, work);
  }
}

/// Runs the closed loop from q (in place: q ends as the final state) and calls
/// observe(const SimulationSample&) at every control instant, t = 0 to duration inclusive.
/// The controller sees the true posture and joint angles (perfect sensing). `Controller` is a
/// CascadedVfoController, a JointLimitedController or anything with the same step();
/// `Sampler` is a ReferenceSampler (reference/reference.hpp), a SetPointSampler or anything with
/// sample(t) returning a ReferenceSample. The loop above with the two as a ReferenceTracker.
template <typename Scalar, int N, typename Controller, typename Sampler, typename Observer>
void simulate_closed_loop(const Vehicle<Scalar, N>& plant, Controller& controller,
                          Sampler& reference, const SimulationParams<Scalar>& sim,
                          StateVector<Scalar, N>& q, Observer&& observe) noexcept {
  ReferenceTracker<Controller, Sampler> tracker(controller, reference);
  simulate_closed_loop(
      plant, tracker, sim, q,
      [&](const SimulationSample<Scalar, N>& x, const LoopStep<Scalar>&) { observe(x); });
}

}  // namespace ntrailer
