// ntrailer._ntrailer: the Python shell over the library (pybind11). It translates only: every
// number comes from the same C++ calls the CLI makes, so results are bit-identical to it.
//
// Conventions: double precision, N given at run time; vectors are numpy float64 arrays
// (copies, never views into the controller); statuses and tasks are Python IntEnums; library
// errors become ntrailer.ScenarioError / ParameterError (ValueError) and OutputError (OSError)
// with the C++ message unchanged.
#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/estimation.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/scaling.hpp>
#include <ntrailer/core/simulation.hpp>
#include <ntrailer/core/status.hpp>
#include <ntrailer/core/vehicle.hpp>
#include <ntrailer/core/vfo.hpp>
#include <ntrailer/guard/joint_guard.hpp>
#include <ntrailer/io/output.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/reference/reference.hpp>
#include <ntrailer/version.hpp>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace py = pybind11;
using namespace pybind11::literals;

namespace nt = ntrailer;

using Vehicle = nt::Vehicle<double>;
using Controller = nt::CascadedVfoController<double>;
using Sampler = nt::ReferenceSampler<double>;
using Posture = nt::Posture<double>;
using Vec2 = nt::Vec2<double>;
using Vec3 = nt::Vec3<double>;
using VectorX = Eigen::VectorXd;

namespace {

// The Python enum classes (enum.IntEnum), created once at import.
py::object& status_enum() {
  static py::object* e = new py::object();  // lives as long as the interpreter
  return *e;
}
py::object& task_enum() {
  static py::object* e = new py::object();
  return *e;
}

}  // namespace

namespace pybind11::detail {

// ControlStatus <-> ntrailer.ControlStatus (IntEnum); accepts the enum, an int or a name.
template <>
struct type_caster<nt::ControlStatus> {
  PYBIND11_TYPE_CASTER(nt::ControlStatus, const_name("ControlStatus"));
  bool load(handle src, bool) {
    if (py::isinstance<py::str>(src)) {
      const std::string s = src.cast<std::string>();
      for (int i = 0; i < 4; ++i)
        if (s == nt::to_string(nt::ControlStatus(i))) {
          value = nt::ControlStatus(i);
          return true;
        }
      return false;
    }
    if (!PyLong_Check(src.ptr())) return false;
    const long v = PyLong_AsLong(src.ptr());
    if (v < 0 || v > 3) return false;
    value = nt::ControlStatus(v);
    return true;
  }
  static handle cast(nt::ControlStatus s, return_value_policy, handle) {
    return status_enum()(int(s)).release();
  }
};

// Task <-> ntrailer.Task (IntEnum); accepts the enum, an int or "set_point"/"tracking".
template <>
struct type_caster<nt::Task> {
  PYBIND11_TYPE_CASTER(nt::Task, const_name("Task"));
  bool load(handle src, bool) {
    if (py::isinstance<py::str>(src)) {
      const std::string s = src.cast<std::string>();
      if (s == "set_point")
        value = nt::Task::set_point;
      else if (s == "tracking")
        value = nt::Task::tracking;
      else
        return false;
      return true;
    }
    if (!PyLong_Check(src.ptr())) return false;
    const long v = PyLong_AsLong(src.ptr());
    if (v < 0 || v > 1) return false;
    value = nt::Task(v);
    return true;
  }
  static handle cast(nt::Task t, return_value_policy, handle) {
    return task_enum()(int(t)).release();
  }
};

}  // namespace pybind11::detail

namespace {

// A vector argument whose size the C++ call assumes: checked here, since the kernels do not.
void require_size(const Eigen::Ref<const VectorX>& v, Eigen::Index size, const char* name) {
  if (v.size() != size)
    throw py::value_error(std::string(name) + ": must have " + std::to_string(size) +
                          " entries (got " + std::to_string(v.size()) + ")");
}

std::string repr_number(double v) {
  return nt::format_number(v);
}

std::string repr_vec(const Eigen::Ref<const VectorX>& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + repr_number(v[i]);
  return s + "]";
}

// Non-finite floats become YAML's spellings so that the loader reports them as it does for a
// file; numpy scalars and arrays become plain Python values.
py::object yaml_safe(py::handle o) {
  if (py::isinstance<py::dict>(o)) {
    py::dict d;
    for (auto kv : py::reinterpret_borrow<py::dict>(o)) d[kv.first] = yaml_safe(kv.second);
    return std::move(d);
  }
  if (py::isinstance<py::list>(o) || py::isinstance<py::tuple>(o)) {
    py::list l;
    for (auto x : o) l.append(yaml_safe(x));
    return std::move(l);
  }
  if (py::isinstance<py::bool_>(o)) return py::reinterpret_borrow<py::object>(o);
  if (py::isinstance<py::array>(o)) return yaml_safe(o.attr("tolist")());
  if (py::hasattr(o, "dtype") && py::hasattr(o, "item")) return yaml_safe(o.attr("item")());
  if (PyFloat_Check(o.ptr())) {
    const double v = PyFloat_AsDouble(o.ptr());
    if (std::isnan(v)) return py::str(".nan");
    if (std::isinf(v)) return py::str(v > 0 ? ".inf" : "-.inf");
    return py::float_(v);
  }
  return py::reinterpret_borrow<py::object>(o);
}

// A scenario given as a Scenario, a dict (serialised to JSON, which the YAML loader reads), a
// built-in name or a file path (str or os.PathLike).
nt::Scenario to_scenario(py::handle arg) {
  if (py::isinstance<nt::Scenario>(arg)) return arg.cast<nt::Scenario>();
  if (py::isinstance<py::dict>(arg)) {
    const std::string text =
        py::module_::import("json").attr("dumps")(yaml_safe(arg)).cast<std::string>();
    return nt::parse_scenario(text, "scenario");
  }
  if (py::isinstance<py::str>(arg)) return nt::load_scenario(arg.cast<std::string>());
  if (py::hasattr(arg, "__fspath__"))
    return nt::load_scenario(py::module_::import("os").attr("fspath")(arg).cast<std::string>());
  throw py::type_error("scenario: must be a dict, a built-in name, a path or a Scenario (got " +
                       std::string(py::str(py::type::of(arg).attr("__name__"))) + ")");
}

py::dict reference_dict(const nt::Reference<double>& ref) {
  py::dict r;
  if (const auto* sp = std::get_if<nt::SetPoint<double>>(&ref)) {
    r["set_point"] =
        py::dict("theta"_a = sp->posture.theta, "x"_a = sp->posture.x, "y"_a = sp->posture.y);
  } else if (const auto* e = std::get_if<nt::EllipseTrajectory<double>>(&ref)) {
    r["trajectory"] =
        py::dict("type"_a = "ellipse", "ax"_a = e->ax, "ay"_a = e->ay, "omega"_a = e->omega,
                 "phase"_a = e->phase, "cx"_a = e->cx, "cy"_a = e->cy);
  } else if (const auto* l = std::get_if<nt::LissajousTrajectory<double>>(&ref)) {
    r["trajectory"] =
        py::dict("type"_a = "lissajous", "ax"_a = l->ax, "ay"_a = l->ay, "wx"_a = l->wx,
                 "wy"_a = l->wy, "px"_a = l->px, "py"_a = l->py, "cx"_a = l->cx, "cy"_a = l->cy);
  }
  return r;
}

// The scenario as the dict a scenario file would give: simulate(scenario.to_dict()) runs the
// same numbers (every double goes through JSON's shortest round-trip text).
py::dict scenario_dict(const nt::Scenario& sc) {
  py::dict tractor("wheel_radius"_a = sc.tractor.wheel_radius,
                   "wheel_base"_a = sc.tractor.wheel_base);
  if (sc.tractor.has_wheel_limit()) tractor["max_wheel_speed"] = sc.tractor.max_wheel_speed;
  py::list trailers;
  for (const auto& t : sc.trailers) {
    py::dict d("length"_a = t.length, "hitch_offset"_a = t.hitch_offset);
    if (std::isfinite(t.joint_limit)) d["joint_limit"] = t.joint_limit;
    trailers.append(d);
  }
  const auto& c = sc.controller;
  const bool set_point = c.vfo.task == nt::Task::set_point;
  py::dict ctl("task"_a = set_point ? "set_point" : "tracking", "k_a"_a = c.vfo.k_a,
               "k_p"_a = c.vfo.k_p, "sigma"_a = c.vfo.sigma, "epsilon"_a = c.vfo.epsilon);
  if (set_point) {
    ctl["eta"] = c.vfo.eta;
    ctl["w"] = c.w;
    ctl["delta"] = c.delta;
  }
  if (!sc.model_lengths.empty()) ctl["lengths"] = sc.model_lengths;
  if (!sc.model_hitch_offsets.empty()) ctl["hitch_offsets"] = sc.model_hitch_offsets;
  if (sc.has_joint_limits())
    ctl["joint_guard"] =
        py::module_::import("json").attr("loads")(nt::joint_guard_json(sc.joint_guard));
  // The tracking-only summary keys are refused for a set-point, as in a file.
  py::dict summary("folding_angle"_a = sc.summary.folding_angle);
  if (c.vfo.task == nt::Task::tracking) {
    summary["tracking_tolerance"] = sc.summary.tracking_tolerance;
    summary["w"] = sc.summary.w;
    if (sc.summary.settling_time) summary["settling_time"] = *sc.summary.settling_time;
  }
  return py::dict(
      "name"_a = sc.name, "description"_a = sc.description,
      "vehicle"_a = py::dict("tractor"_a = tractor, "trailers"_a = trailers), "controller"_a = ctl,
      "reference"_a = reference_dict(sc.reference),
      "initial"_a = py::dict("beta"_a = sc.initial_beta, "theta"_a = sc.initial_posture.theta,
                             "x"_a = sc.initial_posture.x, "y"_a = sc.initial_posture.y),
      "simulation"_a = py::dict("duration"_a = sc.simulation.duration,
                                "control_period"_a = sc.simulation.control_period,
                                "substeps"_a = sc.simulation.substeps),
      "summary"_a = summary);
}

// A finished run: the scenario, the C++ result and its Python views, built once.
struct SimulationResult {
  nt::Scenario scenario;
  nt::RunResult result;
  std::string summary_text;
  py::dict trajectory;
  py::dict summary;
  py::list columns;
};

SimulationResult make_result(nt::Scenario sc, nt::RunResult rr) {
  SimulationResult r;
  r.scenario = std::move(sc);
  r.result = std::move(rr);
  r.summary_text = nt::summary_json(r.scenario, r.result.summary);
  r.summary = py::module_::import("json").attr("loads")(r.summary_text);
  const nt::TrajectoryTable& tab = r.result.trajectory;
  const std::size_t rows = tab.rows(), cols = tab.columns.size();
  for (std::size_t c = 0; c < cols; ++c) {
    py::array_t<double> a(static_cast<py::ssize_t>(rows));
    double* out = a.mutable_data();
    for (std::size_t k = 0; k < rows; ++k) out[k] = tab.values[k * cols + c];
    r.trajectory[py::str(tab.columns[c])] = std::move(a);
    r.columns.append(tab.columns[c]);
  }
  py::array_t<std::uint8_t> status(static_cast<py::ssize_t>(rows));
  for (std::size_t k = 0; k < rows; ++k) status.mutable_data()[k] = std::uint8_t(tab.status[k]);
  r.trajectory["status"] = std::move(status);
  r.columns.append("status");
  return r;
}

Posture posture_from(py::handle h) {
  if (py::isinstance<Posture>(h)) return h.cast<Posture>();
  const std::vector<double> v = h.cast<std::vector<double>>();
  if (v.size() != 3)
    throw py::value_error("posture: must have 3 entries [theta, x, y] (got " +
                          std::to_string(v.size()) + ")");
  return {v[0], v[1], v[2]};
}

}  // namespace

PYBIND11_MODULE(_ntrailer, m) {
  m.doc() =
      "Cascaded VFO control of non-standard N-trailer robots (compiled core of ntrailer).\n\n"
      "Double precision, N trailers given at run time. Angles in rad, lengths in m, times in s.\n"
      "Orientations are continuous (never wrapped); only errors are wrapped onto [-pi, pi).";
  m.attr("__version__") = nt::kVersion;

  // ---- enums -------------------------------------------------------------------------------
  py::object int_enum = py::module_::import("enum").attr("IntEnum");
  {
    py::list members;
    for (int i = 0; i < 4; ++i)
      members.append(py::make_tuple(nt::to_string(nt::ControlStatus(i)), i));
    status_enum() = int_enum("ControlStatus", members, "module"_a = "ntrailer");
    status_enum().attr("__doc__") =
        "Outcome of one control step. The command is finite always, and zero for every status "
        "but ok.\n\n"
        "ok: a command was computed (maybe scaled: see ControlOutput.saturated)\n"
        "goal_reached: set-point within precision, ||W e|| <= delta (Eq. 43): u_0 = 0\n"
        "invalid_input: a non-finite measurement or reference: u_0 = 0\n"
        "numerical_failure: the command came out non-finite: u_0 = 0";
    m.attr("ControlStatus") = status_enum();
  }
  {
    py::list members;
    members.append(py::make_tuple("set_point", 0));
    members.append(py::make_tuple("tracking", 1));
    task_enum() = int_enum("Task", members, "module"_a = "ntrailer");
    task_enum().attr("__doc__") =
        "The motion task (Section 2.2): set_point drives q_N to a constant q_Nr (Eq. 13), "
        "tracking follows q_Nr(t) (Eq. 14).";
    m.attr("Task") = task_enum();
  }

  // ---- errors ------------------------------------------------------------------------------
  py::register_exception<nt::InvalidParameter>(m, "ParameterError", PyExc_ValueError);
  py::register_exception<nt::ScenarioError>(m, "ScenarioError", PyExc_ValueError);
  py::register_exception<nt::OutputError>(m, "OutputError", PyExc_OSError);
  m.attr("ParameterError").attr("__doc__") =
      "A vehicle or controller parameter breaks its rule; the message is the library's line "
      "'<path>: <rule> (got <value>)'.";
  m.attr("ScenarioError").attr("__doc__") =
      "A scenario that cannot be used; the message is exactly the CLI's: "
      "'<key path>: <rule> (got <value>)' or '<file>: <reason>'.";
  m.attr("OutputError").attr("__doc__") = "Run files that cannot be written.";
  for (const char* name : {"ParameterError", "ScenarioError", "OutputError"})
    m.attr(name).attr("__module__") = "ntrailer";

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
           "wheel_radius"_a = 0.0293, "wheel_base"_a = 0.15,
           "max_wheel_speed"_a = std::numeric_limits<double>::infinity())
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
           "length"_a = 0.229, "hitch_offset"_a = 0.048,
           "joint_limit"_a = std::numeric_limits<double>::infinity())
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
            return Trailer{
                t[0].cast<double>(), t[1].cast<double>(),
                t.size() > 2 ? t[2].cast<double>() : std::numeric_limits<double>::infinity()};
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
          [](const Vehicle& v, int i) {
            if (i < 0 || i >= v.trailer_count()) throw py::index_error("trailer index");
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
         int steps) {
        require_size(q, v.trailer_count() + 3, "q");
        if (steps < 1)
          throw py::value_error("steps: must be >= 1 (got " + std::to_string(steps) + ")");
        VectorX out = q;
        nt::Rk4Workspace<double, nt::kDynamic> w(v.trailer_count());
        for (int s = 0; s < steps; ++s) nt::rk4_step(v, out, u0, h, w);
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
           "right"_a = 0.0, "left"_a = 0.0)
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

  // ---- references --------------------------------------------------------------------------
  using Curve = nt::CurvePoint<double>;
  py::class_<Curve>(m, "CurvePoint", "A point of a reference curve: p_r, p_r', p_r''.")
      .def_property_readonly(
          "position", [](const Curve& c) { return Vec2(c.position); }, "[m]")
      .def_property_readonly(
          "velocity", [](const Curve& c) { return Vec2(c.velocity); }, "[m/s]")
      .def_property_readonly(
          "acceleration", [](const Curve& c) { return Vec2(c.acceleration); }, "[m/s^2]");

  using Sample = nt::ReferenceSample<double>;
  py::class_<Sample>(m, "ReferenceSample", "What the controller needs of the reference at t.")
      .def(py::init<>())
      .def(py::init([](const Posture& p, const Vec2& v, const Vec2& a, const Vec2& u) {
             Sample s;
             s.posture = p;
             s.velocity = v;
             s.acceleration = a;
             s.unicycle = u;
             return s;
           }),
           "posture"_a, "velocity"_a = Vec2::Zero(), "acceleration"_a = Vec2::Zero(),
           "unicycle"_a = Vec2::Zero())
      .def_static("set_point", &Sample::set_point, "theta"_a, "x"_a, "y"_a,
                  "A constant posture: zero velocity and acceleration.")
      .def_readwrite("posture", &Sample::posture, "q_Nr = [theta_Nr, x_Nr, y_Nr]")
      .def_property(
          "velocity", [](const Sample& s) { return Vec2(s.velocity); },
          [](Sample& s, const Vec2& v) { s.velocity = v; }, "v_r* = [x_Nr', y_Nr'] [m/s]")
      .def_property(
          "acceleration", [](const Sample& s) { return Vec2(s.acceleration); },
          [](Sample& s, const Vec2& v) { s.acceleration = v; }, "(v_r*)' [m/s^2]")
      .def_property(
          "unicycle", [](const Sample& s) { return Vec2(s.unicycle); },
          [](Sample& s, const Vec2& v) { s.unicycle = v; }, "u_Nr = [omega_Nr, v_Nr] (Eq. 15)")
      .def("__repr__", [](const Sample& s) {
        return "ReferenceSample(theta=" + repr_number(s.posture.theta) +
               ", x=" + repr_number(s.posture.x) + ", y=" + repr_number(s.posture.y) + ")";
      });

  using SetPoint = nt::SetPoint<double>;
  py::class_<SetPoint>(m, "SetPoint", "A constant posture q_Nr (Eq. 13).")
      .def(py::init([](double theta, double x, double y) {
             return SetPoint{{theta, x, y}};
           }),
           "theta"_a, "x"_a, "y"_a)
      .def_readwrite("posture", &SetPoint::posture)
      .def("__repr__", [](const SetPoint& s) {
        return "SetPoint(theta=" + repr_number(s.posture.theta) +
               ", x=" + repr_number(s.posture.x) + ", y=" + repr_number(s.posture.y) + ")";
      });

  using Ellipse = nt::EllipseTrajectory<double>;
  py::class_<Ellipse>(m, "EllipseTrajectory",
                      "x = cx + ax cos(omega t + phase), y = cy + ay sin(omega t + phase) (E3).")
      .def(py::init([](double ax, double ay, double omega, double phase, double cx, double cy) {
             return Ellipse{ax, ay, omega, phase, cx, cy};
           }),
           "ax"_a = 0.6, "ay"_a = 0.4, "omega"_a = 0.1, "phase"_a = 0.0, "cx"_a = 0.0, "cy"_a = 0.0)
      .def_readwrite("ax", &Ellipse::ax, "[m]")
      .def_readwrite("ay", &Ellipse::ay, "[m]")
      .def_readwrite("omega", &Ellipse::omega, "[rad/s], != 0")
      .def_readwrite("phase", &Ellipse::phase, "[rad]")
      .def_readwrite("cx", &Ellipse::cx, "[m]")
      .def_readwrite("cy", &Ellipse::cy, "[m]")
      .def("evaluate", &Ellipse::evaluate, "t"_a, "Position, velocity, acceleration at t [s].")
      .def("__repr__", [](const Ellipse& e) {
        return "EllipseTrajectory(ax=" + repr_number(e.ax) + ", ay=" + repr_number(e.ay) +
               ", omega=" + repr_number(e.omega) + ", phase=" + repr_number(e.phase) +
               ", cx=" + repr_number(e.cx) + ", cy=" + repr_number(e.cy) + ")";
      });

  using Lissajous = nt::LissajousTrajectory<double>;
  py::class_<Lissajous>(m, "LissajousTrajectory",
                        "x = cx + ax sin(wx t + px), y = cy + ay sin(wy t + py) (E4: wx = 2 wy).")
      .def(py::init([](double ax, double ay, double wx, double wy, double px, double py_, double cx,
                       double cy) { return Lissajous{ax, ay, wx, wy, px, py_, cx, cy}; }),
           "ax"_a = 0.6, "ay"_a = 0.6, "wx"_a = 0.2, "wy"_a = 0.1, "px"_a = 0.0, "py"_a = 0.0,
           "cx"_a = 0.0, "cy"_a = 0.0)
      .def_readwrite("ax", &Lissajous::ax, "[m]")
      .def_readwrite("ay", &Lissajous::ay, "[m]")
      .def_readwrite("wx", &Lissajous::wx, "[rad/s]")
      .def_readwrite("wy", &Lissajous::wy, "[rad/s]")
      .def_readwrite("px", &Lissajous::px, "[rad]")
      .def_readwrite("py", &Lissajous::py, "[rad]")
      .def_readwrite("cx", &Lissajous::cx, "[m]")
      .def_readwrite("cy", &Lissajous::cy, "[m]")
      .def("evaluate", &Lissajous::evaluate, "t"_a, "Position, velocity, acceleration at t [s].")
      .def("__repr__", [](const Lissajous& l) {
        return "LissajousTrajectory(ax=" + repr_number(l.ax) + ", ay=" + repr_number(l.ay) +
               ", wx=" + repr_number(l.wx) + ", wy=" + repr_number(l.wy) +
               ", px=" + repr_number(l.px) + ", py=" + repr_number(l.py) +
               ", cx=" + repr_number(l.cx) + ", cy=" + repr_number(l.cy) + ")";
      });

  m.def("unicycle_velocity", &nt::unicycle_velocity<double>, "point"_a, "sigma"_a,
        "Eq. 15 inverted: u_Nr = [omega_Nr, v_Nr] that follows the curve with strategy sigma.");

  py::class_<Sampler>(m, "ReferenceSampler",
                      "Samples a reference over time with theta_Nr kept continuous "
                      "(Atan2c, nearest branch). Times must not go backwards; reset() restarts.")
      .def(py::init<const nt::Reference<double>&, double>(), "reference"_a, "sigma"_a)
      .def("sample", &Sampler::sample, "t"_a, "The reference at t [s].")
      .def(
          "sample_many",
          [](Sampler& s, const std::vector<double>& times) {
            const py::ssize_t n = py::ssize_t(times.size());
            py::array_t<double> out({n, py::ssize_t(7)});
            auto o = out.mutable_unchecked<2>();
            for (py::ssize_t k = 0; k < n; ++k) {
              const Sample r = s.sample(times[std::size_t(k)]);
              const double row[7] = {r.posture.theta, r.posture.x,   r.posture.y,  r.velocity.x(),
                                     r.velocity.y(),  r.unicycle[0], r.unicycle[1]};
              for (int c = 0; c < 7; ++c) o(k, c) = row[c];
            }
            return out;
          },
          "times"_a,
          "Samples at increasing times; rows [theta_r, x_r, y_r, x_r', y_r', omega_Nr, v_Nr].")
      .def("reset", &Sampler::reset)
      .def_property_readonly("reference", &Sampler::reference)
      .def_property_readonly("sigma", &Sampler::sigma);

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
           "vision_weight"_a = 0.02, "mbe"_a = false,
           "vision_weight is w_2 of Eq. 42 in [0, 1] (w_1 = 1 - w_2); mbe selects the wheel-"
           "encoder input (MbE) instead of the predicted one (PbE).")
      .def_readonly("vision_weight", &EstParams::vision_weight, "w_2 of Eq. 42")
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
          "fuse", [](Estimator& e, py::handle q) { return e.fuse(posture_from(q)); }, "vision"_a,
          "Eq. 42 with a camera posture (any angle branch); False for a non-finite one.")
      .def_property_readonly("estimate", &Estimator::estimate, "q^_N [rad, m, m]");
  m.def(
      "predicted_last_trailer_velocity",
      [](const nt::Vehicle<double>& model, const Eigen::VectorXd& beta,
         const nt::Velocity<double>& u0s) {
        if (beta.size() != model.trailer_count())
          throw py::value_error("beta: must have one entry per trailer");
        return nt::predicted_last_trailer_velocity(model, beta, u0s);
      },
      "model"_a, "beta"_a, "u0s"_a, "PbE input: u~_N = J_N ... J_1 u_0s (Eq. 11).");

  // ---- controller --------------------------------------------------------------------------
  using Vfo = nt::VfoParams<double>;
  py::class_<Vfo>(m, "VfoParams", "Design parameters of the VFO outer loop (Eq. 25-34).")
      .def(py::init([](nt::Task task, double k_a, double k_p, double eta, double sigma,
                       double epsilon) { return Vfo{task, k_a, k_p, eta, sigma, epsilon}; }),
           "task"_a = nt::Task::set_point, "k_a"_a = 2.0, "k_p"_a = 1.0, "eta"_a = 0.8,
           "sigma"_a = -1.0, "epsilon"_a = 0.0)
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
           "task"_a = nt::Task::set_point, "k_a"_a = 2.0, "k_p"_a = 1.0, "eta"_a = 0.8,
           "sigma"_a = -1.0, "epsilon"_a = 0.0, "w"_a = 0.0316227766016838, "delta"_a = 0.02)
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

  // ---- joint-limit guard (beyond the paper; docs/joint-guard.md) ------------------------------
  using GuardParams = nt::JointGuardParams<double>;
  py::class_<GuardParams>(m, "JointGuardParams",
                          "Tuning of the joint-limit guard and its pull-up recovery (the keys of "
                          "a scenario's controller.joint_guard).")
      .def(py::init<>())
      .def_readwrite("guard", &GuardParams::guard, "scale commands so no joint crosses its limit")
      .def_readwrite("recovery", &GuardParams::recovery, "pull up when the guard blocks")
      .def_readwrite("control_period", &GuardParams::control_period, "T [s], > 0")
      .def_readwrite("block_factor", &GuardParams::block_factor, "k_g below this is blocked")
      .def_readwrite("block_time", &GuardParams::block_time, "[s] blocked this long: pull-up")
      .def_readwrite("release_fraction", &GuardParams::release_fraction,
                     "geometric release: every |beta_i| <= this * beta_i,max")
      .def_readwrite("pull_up_speed", &GuardParams::pull_up_speed, "v_0 of the pull-up [m/s]")
      .def_readwrite("max_pull_up_time", &GuardParams::max_pull_up_time, "[s] then a timeout")
      .def_readwrite("pull_up_alignment", &GuardParams::pull_up_alignment,
                     "geometric release: heading within this [rad]")
      .def_readwrite("pull_up_gain", &GuardParams::pull_up_gain, "relative to v_p / L_1")
      .def_readwrite("pull_up_turn_fraction", &GuardParams::pull_up_turn_fraction,
                     "share of the smallest limit a steady pull-up turn may need")
      .def_readwrite("reserve", &GuardParams::reserve,
                     "[rad] the guard holds |beta_i| <= beta_i,max - reserve")
      .def_readwrite("approach_distance", &GuardParams::approach_distance,
                     "[chain lengths] ahead of the goal (backward parking, geometric release)")
      .def_readwrite("approach_offset", &GuardParams::approach_offset,
                     "[chain lengths] off the approach axis (geometric release)")
      .def_readwrite("predictive_release", &GuardParams::predictive_release,
                     "release when a rollout of the resumed task finds no block")
      .def_readwrite("release_horizon", &GuardParams::release_horizon, "rollout length [s]")
      .def_readwrite("release_check_interval", &GuardParams::release_check_interval,
                     "[s] between rollouts");

  using Report = nt::GuardReport<double>;
  py::class_<Report>(m, "GuardReport", "What the guarded controller did at its last step.")
      .def_property_readonly(
          "mode", [](const Report& r) { return std::string(nt::to_string(r.mode)); },
          "'task', 'guarded', 'pull_up' or 'resumed' (as trajectory.csv's mode column)")
      .def_readonly("factor", &Report::factor, "k_g applied to the command, in [0, 1]")
      .def_readonly("limiting_joint", &Report::limiting_joint, "0-based joint that set k_g, or -1")
      .def_readonly("pull_ups", &Report::pull_ups, "pull-ups started so far")
      .def_readonly("timeouts", &Report::timeouts, "pull-ups that gave up");

  using Limited = nt::JointLimitedController<double>;
  py::class_<Limited>(m, "JointLimitedController",
                      "The cascaded VFO controller inside the joint-limit guard with pull-up "
                      "recovery. The limits are the model's trailers' joint_limit.")
      .def(py::init<const Vehicle&, const Params&, const GuardParams&>(), "model"_a, "params"_a,
           "guard"_a = GuardParams{}, "Raises ParameterError for a parameter that breaks its rule.")
      .def(
          "step",
          [](Limited& c, const Sample& ref, py::handle q_N, const Eigen::Ref<const VectorX>& beta) {
            require_size(beta, c.model().trailer_count(), "beta");
            return c.step(ref, posture_from(q_N), beta);
          },
          "reference"_a, "q_N"_a, "beta"_a,
          "One guarded step (see CascadedVfoController.step); report tells the mode.")
      .def(
          "set_reference_preview", [](Limited& c, const Sampler& r) { c.set_reference_preview(r); },
          "reference"_a,
          "A copy of the reference for tracking rollouts; then step k must get the sample at "
          "t = k control_period.")
      .def(
          "rollout_feasible",
          [](Limited& c, const Sample& ref, py::handle q_N, const Eigen::Ref<const VectorX>& beta) {
            require_size(beta, c.model().trailer_count(), "beta");
            return c.rollout_feasible(ref, posture_from(q_N), beta);
          },
          "reference"_a, "q_N"_a, "beta"_a,
          "Would the task, resumed from here by a fresh VFO inside the guard, run on the model "
          "for release_horizon without blocking?")
      .def("reset", &Limited::reset, "A new manoeuvre: task mode, counters zeroed.")
      .def_property_readonly("report", &Limited::report)
      .def_property_readonly("pull_up_curvature",
                             py::overload_cast<>(&Limited::pull_up_curvature, py::const_),
                             "kappa_p [1/m]: the pull-up's tractor curvature cap")
      .def_property_readonly("model", &Limited::model)
      .def_property_readonly("guard_params", &Limited::guard_params);

  m.def(
      "joint_guard_factor",
      [](const Vehicle& v, const Eigen::Ref<const VectorX>& beta, const Vec2& u, double period,
         double reserve) {
        require_size(beta, v.trailer_count(), "beta");
        const nt::JointGuardFactor<double> g =
            nt::joint_guard_factor(v, beta, nt::Velocity<double>(u), period, reserve);
        return py::make_tuple(g.factor, g.limiting_joint);
      },
      "vehicle"_a, "beta"_a, "u0"_a, "period"_a, "reserve"_a = 0.0,
      "The guard's (k_g, limiting joint) for command u0 held over period: no joint leaves "
      "|beta_i| <= beta_i,max - reserve in the continuous motion (docs/joint-guard.md).");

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

  py::class_<nt::Scenario>(m, "Scenario",
                           "A validated scenario (load_scenario). Read-only: change a scenario "
                           "through to_dict() and simulate(dict).")
      .def_readonly("name", &nt::Scenario::name)
      .def_readonly("description", &nt::Scenario::description)
      .def_readonly("tractor", &nt::Scenario::tractor)
      .def_readonly("trailers", &nt::Scenario::trailers)
      .def_readonly("controller", &nt::Scenario::controller)
      .def_readonly("model_lengths", &nt::Scenario::model_lengths)
      .def_readonly("model_hitch_offsets", &nt::Scenario::model_hitch_offsets)
      .def_readonly("reference", &nt::Scenario::reference)
      .def_readonly("initial_beta", &nt::Scenario::initial_beta)
      .def_readonly("initial_posture", &nt::Scenario::initial_posture)
      .def_readonly("simulation", &nt::Scenario::simulation)
      .def_property_readonly("trailer_count", &nt::Scenario::trailer_count)
      .def("vehicle", &nt::Scenario::vehicle, "The true vehicle.")
      .def("controller_model", &nt::Scenario::controller_model,
           "The controller's model of the vehicle.")
      .def("initial_state", &nt::Scenario::initial_state,
           "q(0) = [beta_1..beta_N, theta_N, x_N, y_N].")
      .def("to_dict", &scenario_dict,
           "The scenario as a dict in the file schema; simulate() accepts it back.")
      .def("__repr__", [](const nt::Scenario& s) { return "Scenario(name='" + s.name + "')"; });

  m.def("load_scenario", &to_scenario, "scenario"_a,
        "Loads and validates a scenario: a built-in name ('e4'), a file path (YAML or JSON), "
        "a dict in the file schema, or a Scenario. Raises ScenarioError with the CLI's message.");
  m.def(
      "parse_scenario",
      [](const std::string& text, const std::string& source) {
        return nt::parse_scenario(text, source);
      },
      "text"_a, "source"_a = "scenario", "Parses scenario YAML/JSON text.");

  py::class_<nt::BuiltinScenario>(m, "BuiltinScenario", "A scenario compiled into the library.")
      .def_property_readonly("name", [](const nt::BuiltinScenario& b) { return b.name; })
      .def_property_readonly("description",
                             [](const nt::BuiltinScenario& b) { return b.description; })
      .def_property_readonly(
          "yaml", [](const nt::BuiltinScenario& b) { return b.yaml; },
          "The file's text, as under scenarios/.")
      .def("__repr__", [](const nt::BuiltinScenario& b) {
        return std::string("BuiltinScenario(name='") + b.name + "')";
      });
  m.def(
      "builtin_scenarios", []() { return nt::builtin_scenarios(); },
      "The built-in scenarios (the paper's E1-E4), in a stable order.");

  py::class_<SimulationResult>(m, "SimulationResult",
                               "A closed-loop run: the trajectory columns (numpy arrays, one "
                               "row per control instant) and the summary.")
      .def_property_readonly("name", [](const SimulationResult& r) { return r.scenario.name; })
      .def_readonly("scenario", &SimulationResult::scenario)
      .def_readonly("trajectory", &SimulationResult::trajectory,
                    "dict column name -> numpy array, in trajectory.csv's order; 'status' holds "
                    "ControlStatus codes (uint8).")
      .def_readonly("columns", &SimulationResult::columns, "Column names, as in trajectory.csv.")
      .def_readonly("summary", &SimulationResult::summary, "The summary, as in summary.json.")
      .def_readonly("summary_json", &SimulationResult::summary_text, "summary.json's text.")
      .def_property_readonly("samples",
                             [](const SimulationResult& r) { return r.result.trajectory.rows(); })
      .def(
          "__getitem__",
          [](const SimulationResult& r, const std::string& column) -> py::object {
            if (!r.trajectory.contains(column))
              throw py::key_error("no trajectory column '" + column + "'");
            return r.trajectory[py::str(column)];
          },
          "column"_a)
      .def("__len__", [](const SimulationResult& r) { return r.result.trajectory.rows(); })
      .def(
          "statuses",
          [](const SimulationResult& r) {
            py::list out;
            for (nt::ControlStatus s : r.result.trajectory.status) out.append(py::cast(s));
            return out;
          },
          "The status of every instant as ControlStatus members.")
      .def(
          "trajectory_csv",
          [](const SimulationResult& r) {
            std::ostringstream out;
            nt::write_trajectory_csv(out, r.result.trajectory);
            return out.str();
          },
          "trajectory.csv's text.")
      .def(
          "write",
          [](const SimulationResult& r, py::handle dir, bool overwrite) {
            const std::string d = py::module_::import("os").attr("fspath")(dir).cast<std::string>();
            nt::write_run(d, r.scenario, r.result, overwrite);
          },
          "directory"_a, "overwrite"_a = false,
          "Writes trajectory.csv and summary.json as `ntrailer simulate -o DIR` does; raises "
          "OutputError rather than replace an earlier run unless overwrite.")
      .def("__repr__", [](const SimulationResult& r) {
        return "SimulationResult(name='" + r.scenario.name +
               "', samples=" + std::to_string(r.result.trajectory.rows()) + ")";
      });

  m.def(
      "simulate",
      [](py::handle scenario) {
        nt::Scenario sc = to_scenario(scenario);
        nt::RunResult rr;
        {
          py::gil_scoped_release release;
          rr = nt::run_scenario(sc);
        }
        return make_result(std::move(sc), std::move(rr));
      },
      "scenario"_a,
      "Runs a scenario in closed loop, exactly as `ntrailer simulate` does.\n\n"
      "scenario: a built-in name ('e4'), a file path, a dict in the file schema (serialised to "
      "JSON for the loader) or a Scenario.\n"
      "Returns a SimulationResult: result['x_N'] is a numpy array, result.summary a dict.\n"
      "Raises ScenarioError with the CLI's message.");
}
