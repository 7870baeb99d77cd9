// The closed loop of the paper's testbed (Section 4, Fig. 7) in software: the true vehicle, the
// sensors (camera, joint encoders, last-trailer wheel encoders), the posture estimator (Eq. 42),
// the cascaded controller and the wheel drives, each model optional. The outer loop gets the
// estimate, the inner loop the measured joint angles. With every model off the loop performs
// exactly the operations of simulate_closed_loop (simulation.hpp), so its results are equal bit
// for bit. Header-only and allocation-free after setup.
#pragma once

#include <ntrailer/core/estimation.hpp>
#include <ntrailer/core/simulation.hpp>
#include <ntrailer/reference/reference.hpp>
#include <ntrailer/testbed/actuators.hpp>
#include <ntrailer/testbed/random.hpp>
#include <ntrailer/testbed/sensors.hpp>

#include <cstdint>
#include <utility>

namespace ntrailer {

/// Every testbed model of a run, each off by default.
template <typename Scalar, int N = kDynamic>
struct TestbedParams {
  VisionParams<Scalar> vision;
  JointEncoderParams<Scalar> joint_encoders;
  /// Per-joint encoder offsets [rad] added to joint_encoders.offset (dim N, or 0: none).
  JointVector<Scalar, N> joint_offsets{JointVector<Scalar, N>::Zero(N == kDynamic ? 0 : N)};
  WheelEncoderParams<Scalar> wheel_encoders;
  EstimatorParams<Scalar> estimator;
  ActuatorParams<Scalar> actuators;
  /// Seed of every noise source (each draws from its own sub-stream, random.hpp).
  std::uint64_t seed{0};

  bool any_enabled() const noexcept {
    return vision.enabled || joint_encoders.enabled || wheel_encoders.enabled ||
           estimator.enabled || actuators.enabled;
  }
};

/// Checks every enabled model, and that MbE has its wheel encoders.
template <typename Scalar, int N>
CheckResult check_testbed(const TestbedParams<Scalar, N>& tb, Scalar control_period) noexcept {
  if (tb.vision.enabled)
    if (CheckResult c = check_vision(tb.vision, control_period); !c) return c;
  if (tb.joint_encoders.enabled)
    if (CheckResult c = check_joint_encoders(tb.joint_encoders); !c) return c;
  if (tb.wheel_encoders.enabled)
    if (CheckResult c = check_wheel_encoders(tb.wheel_encoders); !c) return c;
  if (tb.estimator.enabled) {
    if (CheckResult c = check_estimator(tb.estimator); !c) return c;
    if (tb.vision.enabled && tb.estimator.latency_compensation &&
        vision_delay_steps(tb.vision, control_period) > kMaxFusionDelay)
      return CheckResult::fail("sensors.vision", -1, "latency", double(tb.vision.latency),
                               "must be within 32 control periods with "
                               "estimation.latency_compensation");
    if (tb.estimator.source == OdometrySource::measurement && !tb.wheel_encoders.enabled)
      return CheckResult::fail("estimation", -1, "odometry", 1, "mbe needs sensors.wheel_encoders");
  }
  if (tb.actuators.enabled)
    if (CheckResult c = check_actuators(tb.actuators); !c) return c;
  return CheckResult::pass();
}

/// The variance of the PbE input u~_N = J_N ... J_1 u_0s (Eq. 11) from the joint encoders'
/// quantisation: each beta_i off by a uniform error of variance D^2 / 12 (D the resolution),
/// carried by the forward differences d u~_N / d beta_i (step D), plus the encoders' noise.
/// `u_tilde`: the input at `beta`; `probe`: workspace of dim N (no allocation).
template <typename Scalar, int N, typename Beta>
Velocity<Scalar> pbe_input_variance(const Vehicle<Scalar, N>& model,
                                    const Eigen::MatrixBase<Beta>& beta,
                                    const Velocity<Scalar>& u0s,
                                    const JointEncoderParams<Scalar>& enc,
                                    const Velocity<Scalar>& u_tilde,
                                    JointVector<Scalar, N>& probe) noexcept {
  const Scalar D = enc.resolution();
  const Scalar step = D > 0 ? D : Scalar(1e-6);
  const Scalar var_beta = D * D / Scalar(12) + enc.noise * enc.noise;
  Velocity<Scalar> var = Velocity<Scalar>::Zero();
  probe = beta;
  for (Eigen::Index i = 0; i < probe.size(); ++i) {
    probe[i] += step;
    const Velocity<Scalar> d = (propagate_from_tractor(model, probe, u0s) - u_tilde) / step;
    probe[i] = beta[i];
    var[0] += d[0] * d[0] * var_beta;
    var[1] += d[1] * d[1] * var_beta;
  }
  return var;
}

/// The variance of the MbE input from the counts' truncation: each count difference is off by the
/// difference of two floors, variance 2/12 counts^2; with c = r_N 2 pi / ppr per count,
/// v_N = c (dR + dL) / (2 T) has c^2 / (12 T^2) and omega_N = c (dR - dL) / (track T) has
/// c^2 / (3 track^2 T^2).
template <typename Scalar>
Velocity<Scalar> mbe_input_variance(const WheelEncoderParams<Scalar>& w, Scalar T) noexcept {
  const Scalar c = w.wheel_radius * Constants<Scalar>::two_pi() / Scalar(w.pulses_per_revolution);
  const Scalar c2 = c * c / (T * T);
  return {c2 / (Scalar(3) * w.track * w.track), c2 / Scalar(12)};
}

/// What the observer sees besides the SimulationSample.
template <typename Scalar, int N>
struct TestbedSample {
  const SimulationSample<Scalar, N>& base;
  Posture<Scalar> feedback;                     ///< the posture the outer loop got (estimate)
  const JointVector<Scalar, N>& beta_measured;  ///< what the inner loop got [rad]
  WheelSpeeds<Scalar> wheels_actual;            ///< actual wheel speeds at t_k [rad/s]
  Velocity<Scalar> tractor_velocity;            ///< actual u_0 at t_k [rad/s, m/s]
  bool vision_delivered;                        ///< a camera frame arrived at this instant
};

/// The kinematic plant: Eq. 10 integrated by RK4 over each substep (simulate_testbed's own).
template <typename Scalar, int N>
struct KinematicStepper {
  const Vehicle<Scalar, N>& plant;
  Rk4Workspace<Scalar, N> work;
  explicit KinematicStepper(const Vehicle<Scalar, N>& v) : plant(v), work(v.trailer_count()) {}
  void advance(StateVector<Scalar, N>& q, const Velocity<Scalar>& u0, Scalar h) noexcept {
    rk4_step(plant, q, u0, h, work);
  }
};

/// The testbed loop on any plant: `stepper.advance(q, u0, h)` moves the true state q over one
/// substep h under the tractor's actual velocity u0 (KinematicStepper: Eq. 10; MujocoStepper,
/// plant/plant.hpp: rigid bodies). `plant` is the true vehicle's geometry (what the drives'
/// wheel speeds and the wheel encoders' model use); otherwise as simulate_testbed below.
template <typename Scalar, int N, typename Stepper, typename Controller, typename Observer>
void simulate_testbed_with(const Vehicle<Scalar, N>& plant, Stepper& stepper,
                           Controller& controller, const SimulationParams<Scalar>& sim,
                           const TestbedParams<Scalar, N>& tb, StateVector<Scalar, N>& q,
                           Observer&& observe) noexcept {
  using Joints = JointVector<Scalar, N>;
  const int n = plant.trailer_count();
  const long periods = sim.periods();
  const Scalar T_p = sim.control_period;
  const Scalar h = T_p / Scalar(sim.substeps);
  const Vehicle<Scalar, N>& model = controller.model();
  const TractorParams<Scalar>& true_tractor = plant.tractor();
  const TractorParams<Scalar>& model_tractor = model.tractor();
  // Commands pass through wheel speeds only when that changes something: drives, or a
  // controller whose r or b differs from the true one.
  const bool wheel_path = tb.actuators.enabled ||
                          model_tractor.wheel_radius != true_tractor.wheel_radius ||
                          model_tractor.wheel_base != true_tractor.wheel_base;

  Random vision_noise(tb.seed, std::uint64_t(RandomStream::vision_noise));
  Random dropout(tb.seed, std::uint64_t(RandomStream::vision_dropout));
  Random joint_noise(tb.seed, std::uint64_t(RandomStream::joint_encoders));
  PostureEstimator<Scalar> estimator(tb.estimator);
  const bool ekf = tb.estimator.method == EstimationMethod::ekf;
  // The EKF's measurement covariance: the camera's noise and quantisation (sensors.hpp).
  PostureEkf<Scalar> filter(
      tb.estimator, camera_variance(tb.vision.orientation_noise, tb.vision.orientation_resolution,
                                    tb.vision.position_noise, tb.vision.position_resolution));
  WheelDrives<Scalar> drives(tb.actuators);
  const int delay = tb.vision.enabled ? vision_delay_steps(tb.vision, T_p) : 0;
  const int fusion_lag = tb.estimator.latency_compensation ? delay : 0;

  Joints beta_m(n), beta_m_prev(n), beta_probe(n);
  Velocity<Scalar> command_prev = Velocity<Scalar>::Zero();
  Scalar wheel_angle_r = 0, wheel_angle_l = 0;
  long long count_r = 0, count_l = 0;
  bool pending = false;
  long pending_k = 0;
  Posture<Scalar> pending_frame{}, held_frame{};

  for (long k = 0; k <= periods; ++k) {
    const Scalar t = Scalar(k) * T_p;
    const Posture<Scalar> truth{q[n], q[n + 1], q[n + 2]};

    // Joint encoders: what the inner loop (and PbE) gets.
    if (tb.joint_encoders.enabled)
      measure_joints(tb.joint_encoders, q.head(n), tb.joint_offsets, joint_noise, beta_m);
    else
      beta_m = q.head(n);

    // Proprioceptive prediction from instant k-1 to k (Section 4.2).
    if (tb.estimator.enabled) {
      if (k == 0) {
        const Posture<Scalar>& e0 = tb.estimator.initial_error;
        const Posture<Scalar> start{truth.theta + e0.theta, truth.x + e0.x, truth.y + e0.y};
        estimator.reset(start);
        filter.reset(start);
      } else {
        Velocity<Scalar> u_tilde;
        Velocity<Scalar> u_var = Velocity<Scalar>::Zero();
        if (tb.estimator.source == OdometrySource::prediction) {
          u_tilde = predicted_last_trailer_velocity(model, beta_m_prev, command_prev);
          if (ekf && tb.joint_encoders.enabled)
            u_var = pbe_input_variance(model, beta_m_prev, command_prev, tb.joint_encoders, u_tilde,
                                       beta_probe);
        } else {
          const long long cr = encoder_count(tb.wheel_encoders, wheel_angle_r);
          const long long cl = encoder_count(tb.wheel_encoders, wheel_angle_l);
          u_tilde = wheel_odometry(tb.wheel_encoders, cr - count_r, cl - count_l, T_p);
          count_r = cr;
          count_l = cl;
          u_var = mbe_input_variance(tb.wheel_encoders, T_p);
        }
        if (ekf)
          filter.predict(u_tilde, u_var, T_p);
        else
          estimator.predict(u_tilde, T_p);
      }
    }
    if (k == 0) held_frame = truth;

    // Camera: capture every T_d, deliver `delay` periods later, fuse by Eq. 42. The frame due now
    // is delivered before this instant's capture: with delay = T_d / T_p (the latency rounds up
    // to a whole camera period, e.g. 8 ms at T_p = T_d = 40 ms) the new capture would otherwise
    // replace it, and no frame would ever arrive. latency < T_d (check_vision) keeps at most one
    // frame in flight.
    bool delivered = false;
    if (tb.vision.enabled) {
      const auto deliver_due = [&] {
        if (!pending || pending_k != k) return;
        pending = false;
        delivered = true;
        if (tb.estimator.enabled && ekf)
          filter.fuse(pending_frame, fusion_lag);
        else if (tb.estimator.enabled)
          estimator.fuse(pending_frame, fusion_lag);
        else  // raw camera feedback, held; its angle kept on a continuous branch
          held_frame = {nearest_branch(pending_frame.theta, held_frame.theta), pending_frame.x,
                        pending_frame.y};
      };
      deliver_due();
      if (k % tb.vision.period_steps == 0) {
        const Posture<Scalar> frame = measure_vision(tb.vision, truth, vision_noise);
        const bool lost = tb.vision.dropout_probability > 0 &&
                          dropout.bernoulli(double(tb.vision.dropout_probability));
        if (!lost) {
          pending = true;
          pending_k = k + delay;
          pending_frame = frame;
        }
      }
      deliver_due();  // no latency: the frame of this instant
    }
    const Posture<Scalar> feedback = tb.estimator.enabled
                                         ? (ekf ? filter.estimate() : estimator.estimate())
                                         : (tb.vision.enabled ? held_frame : truth);

    const auto step = controller.step(t, feedback, beta_m);
    const ControlOutput<Scalar>& control = step.control;
    const WheelSpeeds<Scalar> wheels_now = tb.actuators.enabled ? drives.speeds() : control.wheels;
    const Velocity<Scalar> u0_now =
        wheel_path ? tractor_velocity(true_tractor, wheels_now) : control.command;
    const Velocity<Scalar> u_N = propagate_from_tractor(plant, q.head(n), u0_now);
    observe(
        TestbedSample<Scalar, N>{SimulationSample<Scalar, N>{k, t, q, step.reference, control, u_N},
                                 feedback, beta_m, wheels_now, u0_now, delivered},
        step);
    if (k == periods) break;

    for (int s = 0; s < sim.substeps; ++s) {
      Velocity<Scalar> u0 = control.command;
      if (tb.actuators.enabled)
        u0 = tractor_velocity(true_tractor, drives.advance(control.wheels, h));
      else if (wheel_path)
        u0 = tractor_velocity(true_tractor, control.wheels);
      if (tb.wheel_encoders.enabled) {
        // The last trailer's wheel angles: v_N by the trapezoidal rule over the substep, the
        // turn exactly from theta_N; r_N phi_R,L' = v_N +- omega_N track / 2.
        const Scalar v_before = propagate_from_tractor(plant, q.head(n), u0)[1];
        const Scalar theta_before = q[n];
        stepper.advance(q, u0, h);
        const Scalar v_after = propagate_from_tractor(plant, q.head(n), u0)[1];
        const Scalar ds = h * (v_before + v_after) / Scalar(2);
        const Scalar dturn = (q[n] - theta_before) * tb.wheel_encoders.track / Scalar(2);
        wheel_angle_r += (ds + dturn) / tb.wheel_encoders.wheel_radius;
        wheel_angle_l += (ds - dturn) / tb.wheel_encoders.wheel_radius;
      } else {
        stepper.advance(q, u0, h);
      }
    }
    beta_m_prev = beta_m;
    command_prev = control.command;
  }
}

/// Runs the testbed loop of a loop controller (core/loop_controller.hpp) from q (in place) and
/// calls observe(const TestbedSample&, const Step&) at every control instant; Step is what the
/// controller's step returned (the sample's reference and control refer into it). `plant` is the
/// true vehicle, integrated kinematically (Eq. 10); the controller holds its own model (lengths,
/// offsets, r, b), which PbE uses too, and is fed the estimate and the measured joints.
template <typename Scalar, int N, typename Controller, typename Observer>
void simulate_testbed(const Vehicle<Scalar, N>& plant, Controller& controller,
                      const SimulationParams<Scalar>& sim, const TestbedParams<Scalar, N>& tb,
                      StateVector<Scalar, N>& q, Observer&& observe) noexcept {
  KinematicStepper<Scalar, N> stepper(plant);
  simulate_testbed_with(plant, stepper, controller, sim, tb, q, std::forward<Observer>(observe));
}

/// Runs the testbed loop from q (in place) and calls observe(const TestbedSample&) at every
/// control instant. `plant` is the true vehicle; the controller holds its own model (lengths,
/// offsets, r, b), which PbE uses too. `Controller` is a CascadedVfoController, a
/// JointLimitedController (fed the estimate and the measured joints) or anything with the same
/// step() and model(). The loop above with the two as a ReferenceTracker.
template <typename Scalar, int N, typename Controller, typename Observer>
void simulate_testbed(const Vehicle<Scalar, N>& plant, Controller& controller,
                      ReferenceSampler<Scalar>& reference, const SimulationParams<Scalar>& sim,
                      const TestbedParams<Scalar, N>& tb, StateVector<Scalar, N>& q,
                      Observer&& observe) noexcept {
  ReferenceTracker<Controller, ReferenceSampler<Scalar>> tracker(controller, reference);
  simulate_testbed(plant, tracker, sim, tb, q,
                   [&](const TestbedSample<Scalar, N>& x, const LoopStep<Scalar>&) { observe(x); });
}

}  // namespace ntrailer
