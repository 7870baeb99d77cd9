// ntrailer._ntrailer: the core (vehicle, kinematics, scaling, the VFO law and the cascade).
#include "bindings.hpp"

#include <limits>

namespace ntrailer_python {

void bind_core(py::module_& m) {
  // ---- small value types -------------------------------------------------------------------
  py::class_<Posture>(m, "Posture", "Posture of a segment: orientation and axle midpoint.")
      .def(py::init<>())
      .def(py::init([](double theta, double x, double y) {
             return Posture{theta, x, y};
           }),
           "theta"_a, "x"_a, "y"_a)
      .def_readwrite("theta", &Posture::theta, "[rad], continuous")
      .def_readwrite("x", &Posture::x, "[m]")
      .def_readwrite("y", &Posture::y, "[m]")
      .def(
          "to_array", [](const Posture& p) { return Vec3(p.theta, p.x, p.y); },
          "[theta, x, y] as a numpy array.")
      .def("__iter__", [](const Posture& p) { return py::iter(py::make_tuple(p.theta, p.x, p.y)); })
      .def("__eq__",
           [](const Posture& a, const Posture& b) {
             return a.theta == b.theta && a.x == b.x && a.y == b.y;
           })
      .def(py::pickle(
          [](const Posture& p) { return py::make_tuple(p.theta, p.x, p.y); },
          [](const py::tuple& t) {
            return Posture{t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>()};
          }))
      .def("__repr__", [](const Posture& p) {
        return "Posture(theta=" + repr_number(p.theta) + ", x=" + repr_number(p.x) +
               ", y=" + repr_number(p.y) + ")";
      });

  using Tractor = nt::TractorParams<double>;
  py::class_<Tractor>(m, "TractorParams", "Tractor parameters (checked when a Vehicle is built).")
      .def(py::init([](double r, double b, double w) {
             return Tractor{r, b, w};
           }),
           "wheel_radius"_a = Tractor{}.wheel_radius, "wheel_base"_a = Tractor{}.wheel_base,
           "max_wheel_speed"_a = Tractor{}.max_wheel_speed)
      .def_readwrite("wheel_radius", &Tractor::wheel_radius, "r [m], > 0")
      .def_readwrite("wheel_base", &Tractor::wheel_base, "b [m], > 0 (distance between the wheels)")
      .def_readwrite("max_wheel_speed", &Tractor::max_wheel_speed,
                     "omega_w,max [rad/s], > 0; inf means unlimited (no scaling)")
      .def_property_readonly("has_wheel_limit", &Tractor::has_wheel_limit)
      .def(py::pickle(
          [](const Tractor& t) {
            return py::make_tuple(t.wheel_radius, t.wheel_base, t.max_wheel_speed);
          },
          [](const py::tuple& t) {
            return Tractor{t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>()};
          }))
      .def("__repr__", [](const Tractor& t) {
        return "TractorParams(wheel_radius=" + repr_number(t.wheel_radius) +
               ", wheel_base=" + repr_number(t.wheel_base) +
               ", max_wheel_speed=" + repr_number(t.max_wheel_speed) + ")";
      });

  using Trailer = nt::TrailerParams<double>;
  py::class_<Trailer>(m, "TrailerParams", "Parameters of one trailer (checked by Vehicle).")
      .def(py::init([](double l, double h, double limit) {
             return Trailer{l, h, limit};
           }),
           "length"_a = Trailer{}.length, "hitch_offset"_a = Trailer{}.hitch_offset,
           "joint_limit"_a = Trailer{}.joint_limit)
      .def_readwrite("length", &Trailer::length,
                     "L_i [m], > 0: hitch point to the trailer's axle midpoint")
      .def_readwrite("hitch_offset", &Trailer::hitch_offset,
                     "L_hi [m], != 0: hitch point to the preceding axle, > 0 behind it")
      .def_readwrite("joint_limit", &Trailer::joint_limit,
                     "beta_i,max [rad], > 0; inf (the default) for none. Only "
                     "JointLimitedController uses it.")
      .def(py::pickle(
          [](const Trailer& t) { return py::make_tuple(t.length, t.hitch_offset, t.joint_limit); },
          [](const py::tuple& t) {
            return Trailer{t[0].cast<double>(), t[1].cast<double>(),
                           t.size() > 2 ? t[2].cast<double>() : Trailer{}.joint_limit};
          }))
      .def("__repr__", [](const Trailer& t) {
        return "TrailerParams(length=" + repr_number(t.length) +
               ", hitch_offset=" + repr_number(t.hitch_offset) +
               (std::isfinite(t.joint_limit) ? ", joint_limit=" + repr_number(t.joint_limit) : "") +
               ")";
      });

  // ---- vehicle -----------------------------------------------------------------------------
  py::class_<Vehicle>(m, "Vehicle",
                      "The nSNT vehicle (Section 2.1): a tractor and N >= 1 trailers. Immutable; "
                      "validated at construction (ParameterError).")
      .def(py::init([](const Tractor& t, const std::vector<Trailer>& trailers) {
             return Vehicle(t, trailers);
           }),
           "tractor"_a, "trailers"_a,
           "Raises ParameterError, e.g. 'trailers[1].hitch_offset: must be non-zero for a "
           "non-standard N-trailer (got 0)'.")
      .def_static(
          "check",
          [](const Tractor& t, const std::vector<Trailer>& trailers) -> py::object {
            nt::CheckResult why;
            if (Vehicle::create(t, trailers, &why)) return py::none();
            return py::str(nt::check_message(why));
          },
          "tractor"_a, "trailers"_a,
          "Non-raising validation: None when valid, else the error message.")
      .def_property_readonly("trailer_count", &Vehicle::trailer_count, "N")
      .def_property_readonly("tractor", &Vehicle::tractor)
      .def_property_readonly("trailers",
                             [](const Vehicle& v) {
                               std::vector<Trailer> t;
                               for (int i = 0; i < v.trailer_count(); ++i)
                                 t.push_back(v.trailer(i));
                               return t;
                             })
      .def(
          "trailer",
          [](const Vehicle& v, const py::object& index) {
            const int i = int(checked_integer(index, std::numeric_limits<int>::min(),
                                              std::numeric_limits<int>::max(), "i"));
            if (i < 0 || i >= v.trailer_count())
              throw py::index_error("i: must be in [0, " + std::to_string(v.trailer_count()) +
                                    ") (got " + std::to_string(i) + ")");
            return v.trailer(i);
          },
          "i"_a, "Trailer i, 0-based.")
      .def_property_readonly(
          "lengths", [](const Vehicle& v) { return VectorX(v.lengths()); }, "L_1..L_N [m] (dim N)")
      .def_property_readonly(
          "hitch_offsets", [](const Vehicle& v) { return VectorX(v.hitch_offsets()); },
          "L_h1..L_hN [m] (dim N)")
      .def_property_readonly(
          "joint_limits", [](const Vehicle& v) { return VectorX(v.joint_limits()); },
          "beta_1,max..beta_N,max [rad] (dim N), inf where a joint has none")
      .def_property_readonly("max_angular_velocity", &Vehicle::max_angular_velocity,
                             "2 r / b omega_w,max [rad/s] (Eq. 41), inf without a limit")
      .def_property_readonly("max_linear_velocity", &Vehicle::max_linear_velocity,
                             "r omega_w,max [m/s] (Eq. 41), inf without a limit")
      .def(py::pickle(
          [](const Vehicle& v) {
            std::vector<Trailer> t;
            for (int i = 0; i < v.trailer_count(); ++i) t.push_back(v.trailer(i));
            return py::make_tuple(v.tractor(), t);
          },
          [](const py::tuple& t) {
            return Vehicle(t[0].cast<Tractor>(), t[1].cast<std::vector<Trailer>>());
          }))
      .def("__repr__", [](const Vehicle& v) {
        return "Vehicle(trailers=" + std::to_string(v.trailer_count()) +
               ", lengths=" + repr_vec(v.lengths()) +
               ", hitch_offsets=" + repr_vec(v.hitch_offsets()) + ")";
      });

  // ---- kinematics --------------------------------------------------------------------------
  m.def("wrap_to_pi", &nt::wrap_to_pi<double>, "angle"_a,
        "The paper's F (Eq. 16): the angle wrapped onto [-pi, pi).");
  m.def("joint_matrix", &nt::joint_matrix<double>, "trailer"_a, "beta"_a,
        "Eq. 8: J_i(beta_i) (2x2), u_i = J_i u_(i-1).");
  m.def("inverse_joint_matrix", &nt::inverse_joint_matrix<double>, "trailer"_a, "beta"_a,
        "Eq. 9: J_i^-1(beta_i) (2x2), u_(i-1) = J_i^-1 u_i.");
  m.def(
      "propagate_from_tractor",
      [](const Vehicle& v, const Eigen::Ref<const VectorX>& beta, const Vec2& u0) {
        require_size(beta, v.trailer_count(), "beta");
        return nt::propagate_from_tractor(v, beta, u0);
      },
      "vehicle"_a, "beta"_a, "u0"_a,
      "Eq. 11: u_N = J_N ... J_1 u_0, the last trailer's [omega_N, v_N] for the tractor's "
      "[omega_0, v_0].");
  m.def(
      "propagate_from_last_trailer",
      [](const Vehicle& v, const Eigen::Ref<const VectorX>& beta, const Vec2& uN) {
        require_size(beta, v.trailer_count(), "beta");
        return nt::propagate_from_last_trailer(v, beta, uN);
      },
      "vehicle"_a, "beta"_a, "uN"_a,
      "Eq. 12: u_0 = J_1^-1 ... J_N^-1 u_N, the tractor input that gives the last trailer u_N.");
  m.def(
      "state_derivative",
      [](const Vehicle& v, const Eigen::Ref<const VectorX>& q, const Vec2& u0) {
        require_size(q, v.trailer_count() + 3, "q");
        VectorX qdot(q.size());
        nt::state_derivative(v, q, u0, qdot);
        return qdot;
      },
      "vehicle"_a, "q"_a, "u0"_a,
      "Eq. 10: q' = S(q) u_0 for q = [beta_1..beta_N, theta_N, x_N, y_N] (dim N + 3).");
  m.def(
      "rk4_step",
      [](const Vehicle& v, const Eigen::Ref<const VectorX>& q, const Vec2& u0, double h,
         const py::object& count) {
        require_size(q, v.trailer_count() + 3, "q");
        const long long steps = checked_integer(count, 1, std::numeric_limits<int>::max(), "steps");
        VectorX out = q;
        nt::Rk4Workspace<double, nt::kDynamic> w(v.trailer_count());
        for (long long s = 0; s < steps; ++s) nt::rk4_step(v, out, u0, h, w);
        return out;
      },
      "vehicle"_a, "q"_a, "u0"_a, "h"_a, "steps"_a = 1,
      "`steps` classical RK4 steps of Eq. 10 of length h [s] each with u_0 held; returns the "
      "new q (the argument is not modified). The simulator uses steps = substeps, "
      "h = T_p / substeps.");

  using SegmentPose = nt::SegmentPose<double>;
  py::class_<SegmentPose>(m, "SegmentPose", "Geometry of one segment.")
      .def_readonly("posture", &SegmentPose::posture, "theta_i [rad], axle midpoint P_i [m]")
      .def_property_readonly(
          "hitch", [](const SegmentPose& s) { return Vec2(s.hitch); },
          "trailer i: the joint H_i pulling it [m]; tractor: P_0")
      .def("__repr__", [](const SegmentPose& s) {
        return "SegmentPose(theta=" + repr_number(s.posture.theta) +
               ", x=" + repr_number(s.posture.x) + ", y=" + repr_number(s.posture.y) + ", hitch=[" +
               repr_number(s.hitch.x()) + ", " + repr_number(s.hitch.y()) + "])";
      });
  m.def(
      "segment_poses",
      [](const Vehicle& v, const Eigen::Ref<const VectorX>& q) {
        require_size(q, v.trailer_count() + 3, "q");
        std::vector<SegmentPose> out(std::size_t(v.trailer_count() + 1));
        nt::segment_poses(v, q, out);
        return out;
      },
      "vehicle"_a, "q"_a,
      "Poses of all N + 1 segments from q: [0] the tractor, [i] trailer i (Fig. 1).");

  using Wheels = nt::WheelSpeeds<double>;
  py::class_<Wheels>(m, "WheelSpeeds", "Angular velocities of the tractor's wheels [rad/s].")
      .def(py::init([](double r, double l) {
             return Wheels{r, l};
           }),
           "right"_a = Wheels{}.right, "left"_a = Wheels{}.left)
      .def_readwrite("right", &Wheels::right, "omega_R [rad/s]")
      .def_readwrite("left", &Wheels::left, "omega_L [rad/s]")
      .def("__repr__", [](const Wheels& w) {
        return "WheelSpeeds(right=" + repr_number(w.right) + ", left=" + repr_number(w.left) + ")";
      });
  m.def("wheel_speeds", &nt::wheel_speeds<double>, "tractor"_a, "u0"_a,
        "Eq. 37: [omega_R, omega_L] = T^-1 u_0.");
  m.def("tractor_velocity", &nt::tractor_velocity<double>, "tractor"_a, "wheels"_a,
        "Inverse of Eq. 37: u_0 = T [omega_R, omega_L].");
  using Scaled = nt::ScaledCommand<double>;
  py::class_<Scaled>(m, "ScaledCommand", "A command scaled to the wheel limit (Eq. 38-40).")
      .def_property_readonly(
          "command", [](const Scaled& s) { return Vec2(s.command); },
          "u_0s = k_s u_0c [rad/s, m/s]")
      .def_readonly("wheels", &Scaled::wheels)
      .def_readonly("scale", &Scaled::scale, "k_s in (0, 1]")
      .def_readonly("saturated", &Scaled::saturated, "k_s < 1");
  m.def(
      "scale_command",
      [](const nt::TractorParams<double>& t, const nt::Velocity<double>& u0c) {
        return nt::scale_command(t, u0c);
      },
      "tractor"_a, "u0c"_a,
      "Eq. 38-40: scales u_0c so that both wheels stay within max_wheel_speed, keeping its "
      "curvature.");

  // ---- controller --------------------------------------------------------------------------
  using Vfo = nt::VfoParams<double>;
  py::class_<Vfo>(m, "VfoParams", "Design parameters of the VFO outer loop (Eq. 25-34).")
      .def(py::init([](nt::Task task, double k_a, double k_p, double eta, double sigma,
                       double epsilon) { return Vfo{task, k_a, k_p, eta, sigma, epsilon}; }),
           "task"_a = Vfo{}.task, "k_a"_a = Vfo{}.k_a, "k_p"_a = Vfo{}.k_p, "eta"_a = Vfo{}.eta,
           "sigma"_a = Vfo{}.sigma, "epsilon"_a = Vfo{}.epsilon)
      .def_readwrite("task", &Vfo::task)
      .def_readwrite("k_a", &Vfo::k_a, "orienting gain > 0 [1/s] (Eq. 25)")
      .def_readwrite("k_p", &Vfo::k_p, "position gain > 0 [1/s] (Eq. 25)")
      .def_readwrite("eta", &Vfo::eta, "directing gain in (0, k_p) [1/s], set-point (Eq. 32)")
      .def_readwrite("sigma", &Vfo::sigma, "-1 backward, +1 forward (Eq. 27)")
      .def_readwrite("epsilon", &Vfo::epsilon, "envelope on ||h*|| [m/s] >= 0 (Remark 1)");

  using Params = nt::ControllerParams<double>;
  py::class_<Params>(m, "ControllerParams",
                     "Tuning of the cascaded controller (checked when a controller is built).")
      .def(py::init([](nt::Task task, double k_a, double k_p, double eta, double sigma,
                       double epsilon, double w, double delta) {
             return Params{Vfo{task, k_a, k_p, eta, sigma, epsilon}, w, delta};
           }),
           "task"_a = Vfo{}.task, "k_a"_a = Vfo{}.k_a, "k_p"_a = Vfo{}.k_p, "eta"_a = Vfo{}.eta,
           "sigma"_a = Vfo{}.sigma, "epsilon"_a = Vfo{}.epsilon, "w"_a = Params{}.w,
           "delta"_a = Params{}.delta)
      .def_readwrite("vfo", &Params::vfo)
      .def_property(
          "task", [](const Params& p) { return p.vfo.task; },
          [](Params& p, nt::Task t) { p.vfo.task = t; })
      .def_property(
          "k_a", [](const Params& p) { return p.vfo.k_a; },
          [](Params& p, double v) { p.vfo.k_a = v; }, "orienting gain > 0 [1/s] (Eq. 25)")
      .def_property(
          "k_p", [](const Params& p) { return p.vfo.k_p; },
          [](Params& p, double v) { p.vfo.k_p = v; }, "position gain > 0 [1/s] (Eq. 25)")
      .def_property(
          "eta", [](const Params& p) { return p.vfo.eta; },
          [](Params& p, double v) { p.vfo.eta = v; }, "in (0, k_p) [1/s], set-point (Eq. 32)")
      .def_property(
          "sigma", [](const Params& p) { return p.vfo.sigma; },
          [](Params& p, double v) { p.vfo.sigma = v; }, "-1 backward, +1 forward (Eq. 27)")
      .def_property(
          "epsilon", [](const Params& p) { return p.vfo.epsilon; },
          [](Params& p, double v) { p.vfo.epsilon = v; }, "envelope [m/s] >= 0 (Remark 1)")
      .def_readwrite("w", &Params::w, "w of W = diag{w, 1, 1} in (0, 1] (Eq. 17), set-point")
      .def_readwrite("delta", &Params::delta, "stop precision on ||W e|| [m] >= 0 (Eq. 43)")
      .def_static(
          "check",
          [](const Params& p) -> py::object {
            const nt::CheckResult c = nt::check_controller(p);
            if (c) return py::none();
            return py::str(nt::check_message(c));
          },
          "params"_a, "Non-raising validation: None when valid, else the error message.")
      .def(py::pickle(
          [](const Params& p) {
            return py::make_tuple(p.vfo.task, p.vfo.k_a, p.vfo.k_p, p.vfo.eta, p.vfo.sigma,
                                  p.vfo.epsilon, p.w, p.delta);
          },
          [](const py::tuple& t) {
            return Params{Vfo{t[0].cast<nt::Task>(), t[1].cast<double>(), t[2].cast<double>(),
                              t[3].cast<double>(), t[4].cast<double>(), t[5].cast<double>()},
                          t[6].cast<double>(), t[7].cast<double>()};
          }))
      .def("__repr__", [](const Params& p) {
        return std::string("ControllerParams(task=") +
               (p.vfo.task == nt::Task::tracking ? "tracking" : "set_point") +
               ", k_a=" + repr_number(p.vfo.k_a) + ", k_p=" + repr_number(p.vfo.k_p) +
               ", eta=" + repr_number(p.vfo.eta) + ", sigma=" + repr_number(p.vfo.sigma) +
               ", epsilon=" + repr_number(p.vfo.epsilon) + ", w=" + repr_number(p.w) +
               ", delta=" + repr_number(p.delta) + ")";
      });

  using Output = nt::ControlOutput<double>;
  py::class_<Output>(m, "ControlOutput", "Result of one control step: command and diagnostics.")
      .def_readonly("status", &Output::status)
      .def_property_readonly(
          "command", [](const Output& o) { return Vec2(o.command); },
          "u_0s = [omega_0, v_0] to apply [rad/s, m/s]")
      .def_property_readonly(
          "nominal", [](const Output& o) { return Vec2(o.nominal); },
          "u_0c before scaling (Eq. 20)")
      .def_property_readonly(
          "phi", [](const Output& o) { return Vec2(o.phi); },
          "u_Nc = Phi (Eq. 23), zero when stopped")
      .def_readonly("wheels", &Output::wheels, "T^-1 u_0s [rad/s]")
      .def_readonly("scale", &Output::scale, "k_s (Eq. 38)")
      .def_readonly("saturated", &Output::saturated, "k_s < 1")
      .def_property_readonly(
          "error", [](const Output& o) { return Vec3(o.error); },
          "e = [e_theta, e_x, e_y] (Eq. 16)")
      .def_readonly("weighted_error_norm", &Output::weighted_error_norm, "||W e|| (Eq. 17)")
      .def_readonly("theta_a", &Output::theta_a, "auxiliary orientation (Eq. 27) [rad]")
      .def_readonly("theta_a_dot", &Output::theta_a_dot, "Eq. 28 [rad/s]")
      .def_readonly("in_envelope", &Output::in_envelope, "||h*|| <= epsilon (Remark 1)")
      .def("__repr__", [](const Output& o) {
        return std::string("ControlOutput(status=") + nt::to_string(o.status) + ", command=[" +
               repr_number(o.command[0]) + ", " + repr_number(o.command[1]) +
               "], scale=" + repr_number(o.scale) + ")";
      });

  using Memory = nt::VfoMemory<double>;
  py::class_<Memory>(m, "VfoMemory", "What the outer loop keeps between instants.")
      .def_readonly("theta_a", &Memory::theta_a)
      .def_readonly("has_theta_a", &Memory::has_theta_a);

  py::class_<Controller>(m, "CascadedVfoController",
                         "The cascaded VFO controller (Section 3, Fig. 4). `model` is the "
                         "controller's idea of the vehicle, which may differ from the true one.")
      .def(py::init<const Vehicle&, const Params&>(), "model"_a, "params"_a,
           "Raises ParameterError, e.g. 'controller.k_a: must be a finite number > 0 (got 0)'.")
      .def(
          "step",
          [](Controller& c, const Sample& ref, py::handle q_N,
             const Eigen::Ref<const VectorX>& beta) {
            require_size(beta, c.model().trailer_count(), "beta");
            return c.step(ref, posture_from(q_N), beta);
          },
          "reference"_a, "q_N"_a, "beta"_a,
          "One control step: reference sample, the last trailer's posture (Posture or "
          "[theta_N, x_N, y_N]) and the joint angles beta_1..beta_N. A non-finite input gives a "
          "zero command and status invalid_input.")
      .def(
          "step_state",
          [](Controller& c, const Sample& ref, const Eigen::Ref<const VectorX>& q) {
            const int n = c.model().trailer_count();
            require_size(q, n + 3, "q");
            return c.step(ref, Posture{q[n], q[n + 1], q[n + 2]}, q.head(n));
          },
          "reference"_a, "q"_a,
          "step() with the whole configuration q = [beta_1..beta_N, theta_N, x_N, y_N].")
      .def("reset", &Controller::reset, "Forgets theta_a (a new manoeuvre).")
      .def_property_readonly("model", &Controller::model)
      .def_property_readonly("params", &Controller::params)
      .def_property_readonly("memory", &Controller::memory);

  m.def("posture_error", &nt::posture_error<double>, "reference"_a, "q"_a,
        "Eq. 16: e = [F(theta_r - theta_N), x_r - x_N, y_r - y_N].");
  m.def("weighted_error_norm", &nt::weighted_error_norm<double>, "e"_a, "w"_a,
        "||W e|| with W = diag{w, 1, 1} (Eq. 17).");

  // ---- scenarios and runs ------------------------------------------------------------------
  using Sim = nt::SimulationParams<double>;
  py::class_<Sim>(m, "SimulationParams", "Timing of a closed-loop run.")
      .def_readonly("duration", &Sim::duration, "[s]")
      .def_readonly("control_period", &Sim::control_period, "T_p [s]")
      .def_readonly("substeps", &Sim::substeps, "RK4 steps per control period")
      .def_property_readonly("periods", &Sim::periods, "K = duration / T_p");
}

}  // namespace ntrailer_python
