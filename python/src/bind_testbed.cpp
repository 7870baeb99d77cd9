// ntrailer._ntrailer: the testbed models (camera, encoders, estimator, wheel drives).
#include "bindings.hpp"

// Only this file binds the EKF, so its checked caster is declared here.
NTRAILER_BOUND_CLASS(ntrailer::PostureEkf<double>)

namespace ntrailer_python {

void bind_testbed(py::module_& m) {
  // ---- estimator (Section 4.2, Eq. 42) --------------------------------------------------------
  using EstParams = nt::EstimatorParams<double>;
  py::class_<EstParams>(m, "EstimatorParams",
                        "Posture estimator of the last trailer: odometry prediction fused with "
                        "vision (Eq. 42).")
      .def(py::init([](double vision_weight, bool mbe) {
             EstParams p;
             p.enabled = true;
             p.vision_weight = vision_weight;
             p.source = mbe ? nt::OdometrySource::measurement : nt::OdometrySource::prediction;
             if (const nt::CheckResult c = nt::check_estimator(p); !c)
               throw py::value_error(nt::check_message(c));
             return p;
           }),
           "vision_weight"_a = EstParams{}.vision_weight,
           "mbe"_a = EstParams{}.source == nt::OdometrySource::measurement,
           "vision_weight is w_2 of Eq. 42 in [0, 1] (w_1 = 1 - w_2); mbe selects the wheel-"
           "encoder input (MbE) instead of the predicted one (PbE).")
      .def_readonly("vision_weight", &EstParams::vision_weight, "w_2 of Eq. 42")
      .def_readonly("enabled", &EstParams::enabled)
      .def_readonly("source", &EstParams::source, "OdometrySource: PbE or MbE")
      .def_readonly("initial_error", &EstParams::initial_error,
                    "estimate - truth at t = 0 [rad, m, m]")
      .def_readonly("latency_compensation", &EstParams::latency_compensation,
                    "fuse each frame at its capture instant")
      .def_property_readonly(
          "method",
          [](const EstParams& p) {
            return p.method == nt::EstimationMethod::ekf ? "ekf" : "complementary";
          },
          "'complementary' (Eq. 42) or 'ekf'")
      .def_readonly("angular_rate_noise", &EstParams::angular_rate_noise,
                    "EKF: std. dev. of omega~_N beyond quantisation [rad/s]")
      .def_readonly("speed_noise", &EstParams::speed_noise,
                    "EKF: std. dev. of v~_N beyond quantisation [m/s]")
      .def_readonly("initial_orientation_std", &EstParams::initial_orientation_std,
                    "EKF: std. dev. of theta at t = 0 [rad]")
      .def_readonly("initial_position_std", &EstParams::initial_position_std,
                    "EKF: std. dev. of x, y at t = 0 [m]")
      .def_property_readonly(
          "mbe", [](const EstParams& p) { return p.source == nt::OdometrySource::measurement; });
  using Estimator = nt::PostureEstimator<double>;
  py::class_<Estimator>(m, "PostureEstimator",
                        "The estimate q^_N: Euler prediction every T_p, Eq. 42 fusion with each "
                        "camera estimate; theta continuous.")
      .def(py::init([](const EstParams& p, py::handle initial) {
             Estimator e(p);
             e.reset(posture_from(initial));
             return e;
           }),
           "params"_a, "initial"_a)
      .def(
          "reset", [](Estimator& e, py::handle q) { e.reset(posture_from(q)); }, "initial"_a)
      .def("predict", &Estimator::predict, "u_N"_a, "control_period"_a,
           "Euler step with the last trailer's velocity u~_N = [omega_N, v_N] over T_p [s]; "
           "False (estimate unchanged) for a non-finite input.")
      .def(
          "fuse",
          [](Estimator& e, py::handle q, int steps_ago) {
            return e.fuse(posture_from(q), steps_ago);
          },
          "vision"_a, "steps_ago"_a = 0,
          "Eq. 42 with a camera posture (any angle branch) captured steps_ago control periods "
          "back, fused at that instant; False for a non-finite one or one older than the "
          "history.")
      .def_property_readonly("estimate", &Estimator::estimate, "q^_N [rad, m, m]");
  using Ekf = nt::PostureEkf<double>;
  py::class_<Ekf>(m, "PostureEkf",
                  "The extended Kalman filter on the last trailer's posture; delayed frames "
                  "fused at their capture instant (docs/estimation.md).")
      .def(py::init(
               [](const EstParams& p, const Eigen::Vector3d& camera_variance, py::handle initial) {
                 Ekf f(p, camera_variance);
                 f.reset(posture_from(initial));
                 return f;
               }),
           "params"_a, "camera_variance"_a, "initial"_a,
           "camera_variance: R's diagonal [rad^2, m^2, m^2].")
      .def(
          "reset", [](Ekf& f, py::handle q) { f.reset(posture_from(q)); }, "initial"_a)
      .def("predict", &Ekf::predict, "u_N"_a, "u_variance"_a, "control_period"_a,
           "Prediction with u~_N and its variance from the encoders [rad^2/s^2, m^2/s^2]; "
           "False (unchanged) for a non-finite input.")
      .def(
          "fuse",
          [](Ekf& f, py::handle q, int steps_ago) { return f.fuse(posture_from(q), steps_ago); },
          "vision"_a, "steps_ago"_a = 0,
          "Update with a camera posture captured steps_ago periods back; False for a non-finite "
          "one or one older than the history.")
      .def_property_readonly("estimate", &Ekf::estimate, "q^_N [rad, m, m]")
      .def_property_readonly("covariance", &Ekf::covariance, "P (3 x 3) [rad, m]");
  m.def(
      "predicted_last_trailer_velocity",
      [](const nt::Vehicle<double>& model, const Eigen::VectorXd& beta,
         const nt::Velocity<double>& u0s) {
        if (beta.size() != model.trailer_count())
          throw py::value_error("beta: must have one entry per trailer");
        return nt::predicted_last_trailer_velocity(model, beta, u0s);
      },
      "model"_a, "beta"_a, "u0s"_a, "PbE input: u~_N = J_N ... J_1 u_0s (Eq. 11).");

  // ---- sensors, drives and the testbed (Section 4.1; the keys of sensors:, actuators:) -------
  // Plain parameter structs: default-constructed as in C++, checked where the library checks
  // them (loading a scenario, building a run).
  using Vision = nt::VisionParams<double>;
  py::class_<Vision>(m, "VisionParams",
                     "The camera: a frame every period_steps T_p, noise, quantization, latency, "
                     "dropout (sensors.vision).")
      .def(py::init<>())
      .def_readwrite("enabled", &Vision::enabled)
      .def_readwrite("period_steps", &Vision::period_steps, "m >= 1: T_d = m T_p")
      .def_readwrite("latency", &Vision::latency, "[s], in [0, T_d)")
      .def_readwrite("position_resolution", &Vision::position_resolution, "[m], >= 0")
      .def_readwrite("orientation_resolution", &Vision::orientation_resolution, "[rad], >= 0")
      .def_readwrite("position_noise", &Vision::position_noise, "std. dev. [m], >= 0")
      .def_readwrite("orientation_noise", &Vision::orientation_noise, "std. dev. [rad], >= 0")
      .def_readwrite("dropout_probability", &Vision::dropout_probability, "in [0, 1)");

  using Joints = nt::JointEncoderParams<double>;
  py::class_<Joints>(m, "JointEncoderParams",
                     "Absolute joint encoders: quantized, noisy, offset, wrapped "
                     "(sensors.joint_encoders).")
      .def(py::init<>())
      .def_readwrite("enabled", &Joints::enabled)
      .def_readwrite("bits", &Joints::bits, "resolution 2 pi / 2^bits, in [0, 32]; 0: exact")
      .def_readwrite("noise", &Joints::noise, "std. dev. [rad], >= 0")
      .def_readwrite("offset", &Joints::offset, "added to every joint [rad]")
      .def_property_readonly("resolution", &Joints::resolution, "[rad]");

  using WheelEnc = nt::WheelEncoderParams<double>;
  py::class_<WheelEnc>(m, "WheelEncoderParams",
                       "Incremental encoders on the last trailer's wheels "
                       "(sensors.wheel_encoders).")
      .def(py::init<>())
      .def_readwrite("enabled", &WheelEnc::enabled)
      .def_readwrite("pulses_per_revolution", &WheelEnc::pulses_per_revolution, ">= 1")
      .def_readwrite("wheel_radius", &WheelEnc::wheel_radius, "r_N [m], > 0")
      .def_readwrite("track", &WheelEnc::track, "[m], > 0");

  using Actuators = nt::ActuatorParams<double>;
  py::class_<Actuators>(m, "ActuatorParams",
                        "The wheel drives: first-order lag, own speed limit, speed-error factors "
                        "(actuators:).")
      .def(py::init<>())
      .def_readwrite("enabled", &Actuators::enabled)
      .def_readwrite("time_constant", &Actuators::time_constant, "tau [s], >= 0")
      .def_readwrite("max_wheel_speed", &Actuators::max_wheel_speed, "[rad/s], > 0; inf: none")
      .def_readwrite("right_speed_factor", &Actuators::right_speed_factor, "k_R > 0")
      .def_readwrite("left_speed_factor", &Actuators::left_speed_factor, "k_L > 0")
      .def_static(
          "check",
          [](const Actuators& a) -> py::object {
            const nt::CheckResult c = nt::check_actuators(a);
            if (c) return py::none();
            return py::str(nt::check_message(c));
          },
          "params"_a, "Non-raising validation: None when valid, else the error message.");

  using Drives = nt::WheelDrives<double>;
  py::class_<Drives>(m, "WheelDrives", "The two wheel drives' actual speeds and their update.")
      .def(py::init([](const Actuators& a) {
             if (const nt::CheckResult c = nt::check_actuators(a); !c)
               throw py::value_error(nt::check_message(c));
             return Drives(a);
           }),
           "params"_a)
      .def("advance", &Drives::advance, "command"_a, "h"_a,
           "Advances both wheels by h [s] under the held command; returns their mean speeds.")
      .def_property_readonly("speeds", &Drives::speeds, "actual wheel speeds [rad/s]")
      .def(
          "reset", [](Drives& d, const nt::WheelSpeeds<double>& s) { d.reset(s); },
          "speeds"_a = nt::WheelSpeeds<double>{})
      .def_property_readonly("params", &Drives::params);

  using Testbed = nt::TestbedParams<double>;
  py::class_<Testbed>(m, "TestbedParams",
                      "Every testbed model of a run, each off by default (a scenario's sensors:, "
                      "estimation:, actuators: and seed:).")
      .def(py::init<>())
      .def_readwrite("vision", &Testbed::vision)
      .def_readwrite("joint_encoders", &Testbed::joint_encoders)
      .def_property(
          "joint_offsets", [](const Testbed& t) { return VectorX(t.joint_offsets); },
          [](Testbed& t, const VectorX& v) { t.joint_offsets = v; },
          "per-joint encoder offsets [rad] (dim N, or empty)")
      .def_readwrite("wheel_encoders", &Testbed::wheel_encoders)
      .def_readwrite("estimator", &Testbed::estimator)
      .def_readwrite("actuators", &Testbed::actuators)
      .def_readwrite("seed", &Testbed::seed, "seed of every noise source")
      .def_property_readonly("any_enabled", &Testbed::any_enabled);
}

}  // namespace ntrailer_python
