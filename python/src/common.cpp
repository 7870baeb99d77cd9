// ntrailer._ntrailer: the helpers every bind_*.cpp shares (bindings.hpp), the library's enums as
// Python IntEnums and its exceptions as Python ones.
#include "bindings.hpp"

#include <cmath>
#include <limits>
#include <unordered_set>

namespace ntrailer_python {

namespace {

// The members of each enum, as the library spells them (trajectory.csv, summary.json).
template <typename E, int Count>
std::vector<std::string> names_by_to_string() {
  std::vector<std::string> n;
  for (int i = 0; i < Count; ++i) n.emplace_back(nt::to_string(E(i)));
  return n;
}

}  // namespace

template <>
const std::vector<std::string>& enum_names<nt::ControlStatus>() {
  static const auto n = names_by_to_string<nt::ControlStatus, 4>();
  return n;
}
template <>
const std::vector<std::string>& enum_names<nt::Task>() {
  static const std::vector<std::string> n{"set_point", "tracking"};
  return n;
}
template <>
const std::vector<std::string>& enum_names<nt::GuardMode>() {
  static const auto n = names_by_to_string<nt::GuardMode, 4>();
  return n;
}
template <>
const std::vector<std::string>& enum_names<nt::FollowerMode>() {
  static const auto n = names_by_to_string<nt::FollowerMode, 6>();
  return n;
}
template <>
const std::vector<std::string>& enum_names<nt::Guidance>() {
  static const std::vector<std::string> n{"last_trailer", "tractor"};
  return n;
}
template <>
const std::vector<std::string>& enum_names<nt::OdometrySource>() {
  static const std::vector<std::string> n{"prediction", "measurement"};
  return n;
}

template <>
const std::vector<std::string>& enum_names<nt::ControllerType>() {
  static const auto n = names_by_to_string<nt::ControllerType, 4>();
  return n;
}
template <>
const std::vector<std::string>& enum_names<nt::NmpcHessian>() {
  static const std::vector<std::string> n{"exact", "limited_memory"};
  return n;
}
template <>
const std::vector<std::string>& enum_names<nt::NmpcTerminal>() {
  static const std::vector<std::string> n{"riccati", "stage"};
  return n;
}
template <>
const std::vector<std::string>& enum_names<nt::SolverStatus>() {
  static const auto n = names_by_to_string<nt::SolverStatus, 7>();
  return n;
}

std::string class_name(const std::type_info& type) {
  if (const py::detail::type_info* t = py::detail::get_type_info(type)) return t->type->tp_name;
  return py::detail::clean_type_id(type.name());
}

void require_initialised(py::handle src, const std::type_info& type) {
  py::detail::type_info* t = py::detail::get_type_info(type);
  if (!t || !src || !PyObject_TypeCheck(src.ptr(), t->type)) return;
  auto* inst = reinterpret_cast<py::detail::instance*>(src.ptr());
  const py::detail::value_and_holder vh = inst->get_value_and_holder(t, false);
  // Constructed objects own a holder; a view into another object (reference_internal) owns
  // nothing but points at a live value. Anything else came from __new__ alone.
  if (vh && (vh.holder_constructed() || !inst->owned)) return;
  const std::string name = py::str(py::type::of(src).attr("__name__"));
  throw py::type_error(name + ": this object was never initialised (made by " + name +
                       ".__new__ without __init__); create it by calling " + name + "(...)");
}

long long checked_integer(py::handle value, long long lo, long long hi, const std::string& what) {
  if (!PyLong_Check(value.ptr()) || PyBool_Check(value.ptr()))
    throw py::type_error(what + ": must be an int (got " +
                         std::string(py::str(py::type::of(value).attr("__name__"))) + ")");
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(value.ptr(), &overflow);
  if (v == -1 && PyErr_Occurred()) throw py::error_already_set();
  if (overflow != 0 || v < lo || v > hi)
    throw py::value_error(what + ": must be an integer in [" + std::to_string(lo) + ", " +
                          std::to_string(hi) + "] (got " + std::string(py::str(value)) + ")");
  return v;
}

namespace {

// The walk behind python_to_json: a depth limit and the ids of the containers on the current
// path (a container met again on its own path refers to itself; one shared by two branches is
// fine).
class JsonWalk {
 public:
  explicit JsonWalk(std::string root) : root_(root), path_(std::move(root)) {}

  py::object walk(py::handle o, int depth) {
    const bool dict = PyDict_Check(o.ptr());
    const bool list = PyList_Check(o.ptr()) || PyTuple_Check(o.ptr());
    if (dict || list) {
      // Sizes first: a million trailers is refused before megabytes of text are made of them.
      const std::size_t n = std::size_t(PyObject_Length(o.ptr()));
      if (list && path_ == root_ + ".vehicle.trailers" && n > std::size_t(nt::kMaxScenarioTrailers))
        throw nt::ScenarioError(
            "vehicle.trailers",
            "must list at most " + std::to_string(nt::kMaxScenarioTrailers) + " trailers",
            std::to_string(n) + " trailers");
      charge(2 + 2 * n);
      if (depth >= kMaxPythonNesting)
        throw nt::ScenarioError(path_ + ": is nested more than " +
                                std::to_string(kMaxPythonNesting) + " levels deep");
      if (!open_.insert(o.ptr()).second) throw nt::ScenarioError(path_ + ": refers to itself");
      py::object out = dict ? walk_dict(o, depth) : walk_list(o, depth);
      open_.erase(o.ptr());
      return out;
    }
    if (PyUnicode_Check(o.ptr())) {
      charge(std::size_t(PyUnicode_GetLength(o.ptr())) + 2);
      return py::reinterpret_borrow<py::object>(o);
    }
    if (PyBool_Check(o.ptr()) || o.is_none() || PyLong_Check(o.ptr())) {
      charge(PyLong_Check(o.ptr()) && !PyBool_Check(o.ptr())
                 ? std::size_t(_PyLong_NumBits(o.ptr()) / 3 + 2)
                 : 5);
      return py::reinterpret_borrow<py::object>(o);
    }
    if (PyFloat_Check(o.ptr())) {
      charge(24);
      return number(PyFloat_AsDouble(o.ptr()));
    }
    if (py::isinstance<py::array>(o)) return walk(o.attr("tolist")(), depth);
    if (py::hasattr(o, "dtype") && py::hasattr(o, "item")) return walk(o.attr("item")(), depth);
    if (py::hasattr(o, "__fspath__")) return py::module_::import("os").attr("fspath")(o);
    throw nt::ScenarioError(path_ + ": cannot be given as a " +
                            std::string(py::str(py::type::of(o).attr("__name__"))) +
                            " (use dicts, lists, numbers, strings, bools and None)");
  }

 private:
  static py::object number(double v) {
    if (std::isnan(v)) return py::str(".nan");
    if (std::isinf(v)) return py::str(v > 0 ? ".inf" : "-.inf");
    return py::float_(v);
  }

  py::object walk_dict(py::handle o, int depth) {
    py::dict d;
    for (auto kv : py::reinterpret_borrow<py::dict>(o)) {
      if (!PyUnicode_Check(kv.first.ptr()))
        throw nt::ScenarioError(path_ + ": keys must be strings (got " +
                                std::string(py::repr(kv.first)) + ")");
      charge(std::size_t(PyUnicode_GetLength(kv.first.ptr())) + 4);
      const std::size_t mark = path_.size();
      path_ += "." + kv.first.cast<std::string>();
      d[kv.first] = walk(kv.second, depth + 1);
      path_.resize(mark);
    }
    return std::move(d);
  }

  py::object walk_list(py::handle o, int depth) {
    py::list l;
    std::size_t i = 0;
    for (auto x : o) {
      const std::size_t mark = path_.size();
      path_ += "[" + std::to_string(i++) + "]";
      l.append(walk(x, depth + 1));
      path_.resize(mark);
    }
    return std::move(l);
  }

  // Counts (at least) the bytes of JSON text the value becomes: past kMaxScenarioBytes, the
  // loader would refuse the text; refused here before it is made.
  void charge(std::size_t bytes) {
    bytes_ += bytes;
    if (bytes_ > nt::kMaxScenarioBytes)
      throw nt::ScenarioError(root_ + ": is larger than " + std::to_string(nt::kMaxScenarioBytes) +
                              " bytes as a scenario text (the limit of a scenario file)");
  }

  std::string root_;
  std::string path_;
  std::unordered_set<PyObject*> open_;
  std::size_t bytes_{0};
};

}  // namespace

std::string python_to_json(py::handle value, const std::string& root) {
  const py::object plain = JsonWalk(root).walk(value, 0);
  return py::module_::import("json")
      .attr("dumps")(plain, "allow_nan"_a = false)
      .cast<std::string>();
}

nt::Scenario to_scenario(py::handle arg) {
  if (py::isinstance<nt::Scenario>(arg)) return arg.cast<nt::Scenario>();
  if (py::isinstance<py::dict>(arg)) return nt::parse_scenario(python_to_json(arg, "scenario"));
  if (py::isinstance<py::str>(arg)) return nt::load_scenario(arg.cast<std::string>());
  if (py::hasattr(arg, "__fspath__")) return nt::load_scenario(fspath(arg));
  throw py::type_error("scenario: must be a dict, a built-in name, a path or a Scenario (got " +
                       std::string(py::str(py::type::of(arg).attr("__name__"))) + ")");
}

std::vector<py::object> one_or_list(py::handle arg, const std::string& what,
                                    const std::string& expected, bool (*one)(py::handle)) {
  std::vector<py::object> items;
  if (one(arg)) {
    items.push_back(py::reinterpret_borrow<py::object>(arg));
    return items;
  }
  if (!PyList_Check(arg.ptr()) && !PyTuple_Check(arg.ptr()))
    throw py::type_error(what + ": must be " + expected + " or a list of them (got " +
                         std::string(py::str(py::type::of(arg).attr("__name__"))) + ")");
  for (py::handle x : arg) items.push_back(py::reinterpret_borrow<py::object>(x));
  return items;
}

std::string controller_name(py::handle value, const std::string& where) {
  if (PyUnicode_Check(value.ptr())) return value.cast<std::string>();
  try {
    return std::string(nt::to_string(value.cast<nt::ControllerType>()));
  } catch (const py::cast_error&) {
  }
  std::string names;
  for (const std::string& n : enum_names<nt::ControllerType>())
    names += (names.empty() ? "" : ", ") + n;
  throw py::type_error(where + ": must be a controller name, one of " + names +
                       ", or a ControllerType (got " +
                       std::string(py::str(py::type::of(value).attr("__name__"))) + ")");
}

Posture posture_from(py::handle h) {
  if (py::isinstance<Posture>(h)) return h.cast<Posture>();
  const std::vector<double> v = h.cast<std::vector<double>>();
  if (v.size() != 3)
    throw py::value_error("posture: must have 3 entries [theta, x, y] (got " +
                          std::to_string(v.size()) + ")");
  return {v[0], v[1], v[2]};
}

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

std::string fspath(py::handle path) {
  return py::module_::import("os").attr("fspath")(path).cast<std::string>();
}

py::object json_loads(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

namespace {

template <typename E>
void add_enum(py::module_& m, const char* name, const char* doc) {
  py::list members;
  const std::vector<std::string>& names = enum_names<E>();
  for (std::size_t i = 0; i < names.size(); ++i) members.append(py::make_tuple(names[i], int(i)));
  py::object cls =
      py::module_::import("enum").attr("IntEnum")(name, members, "module"_a = "ntrailer");
  cls.attr("__doc__") = doc;
  enum_class<E>() = cls;
  m.attr(name) = cls;
}

}  // namespace

void bind_enums(py::module_& m) {
  add_enum<nt::ControlStatus>(
      m, "ControlStatus",
      "Outcome of one control step. The command is finite always, and zero for every status but "
      "ok.\n\n"
      "ok: a command was computed (maybe scaled: see ControlOutput.saturated)\n"
      "goal_reached: set-point within precision, ||W e|| <= delta (Eq. 43): u_0 = 0\n"
      "invalid_input: a non-finite measurement or reference: u_0 = 0\n"
      "numerical_failure: the command came out non-finite: u_0 = 0");
  add_enum<nt::Task>(m, "Task",
                     "The motion task (Section 2.2): set_point drives q_N to a constant q_Nr "
                     "(Eq. 13), tracking follows q_Nr(t) (Eq. 14).");
  add_enum<nt::GuardMode>(m, "GuardMode",
                          "The law the guarded controller applies at an instant (trajectory.csv's "
                          "mode column): task, guarded, pull_up, resumed.");
  add_enum<nt::FollowerMode>(m, "FollowerMode",
                             "Where a PathFollower is in its life cycle and along its plan.");
  add_enum<nt::Guidance>(m, "Guidance",
                         "The segment the VFO outer loop guides on a path segment: the last "
                         "trailer (the paper's cascade) or the tractor (pulling segments).");
  add_enum<nt::OdometrySource>(m, "OdometrySource",
                               "The estimator's odometry input: prediction (PbE, Eq. 11) or "
                               "measurement (MbE, the last trailer's wheel encoders).");

  add_enum<nt::ControllerType>(m, "ControllerType",
                               "The controller a scenario runs (controller.type): vfo (the "
                               "paper's cascade), nmpc, lqr or pure_pursuit.");
  add_enum<nt::NmpcHessian>(m, "NmpcHessian",
                            "The NMPC's Hessian as Ipopt gets it (controller.nmpc.hessian): "
                            "exact or limited_memory.");
  add_enum<nt::NmpcTerminal>(m, "NmpcTerminal",
                             "The NMPC's terminal cost (controller.nmpc.terminal_cost): riccati "
                             "or stage.");
  add_enum<nt::SolverStatus>(m, "SolverStatus",
                             "How one NMPC control instant went (trajectory.csv's "
                             "solver_status column).");

  // One Python error per kind of caller mistake: the library's configuration errors are
  // ValueErrors (ParameterError for parameters, ScenarioError for scenario and sweep files),
  // output errors OSErrors, a life-cycle misuse a RuntimeError; the C++ message unchanged.
  // Never destroyed: they live as long as the interpreter.
  static auto& parameter_error =
      *new py::exception<nt::InvalidParameter>(m, "ParameterError", PyExc_ValueError);
  static auto& scenario_error =
      *new py::exception<nt::ScenarioError>(m, "ScenarioError", PyExc_ValueError);
  static auto& output_error = *new py::exception<nt::OutputError>(m, "OutputError", PyExc_OSError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const nt::InvalidParameter& e) {
      parameter_error(e.what());
    } catch (const nt::ScenarioError& e) {
      scenario_error(e.what());
    } catch (const nt::SweepError& e) {
      scenario_error(e.what());
    } catch (const nt::PathError& e) {
      parameter_error(e.what());
    } catch (const nt::ConfigurationError& e) {
      parameter_error(e.what());
    } catch (const nt::OutputError& e) {
      output_error(e.what());
    } catch (const nt::LifecycleError& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });
  m.attr("ParameterError").attr("__doc__") =
      "A vehicle, controller or path parameter breaks its rule; the message is the library's "
      "line '<path>: <rule> (got <value>)'.";
  m.attr("ScenarioError").attr("__doc__") =
      "A scenario or sweep that cannot be used; the message is exactly the CLI's: "
      "'<key path>: <rule> (got <value>)' or '<file>: <reason>'.";
  m.attr("OutputError").attr("__doc__") = "Run or sweep files that cannot be written.";
  for (const char* name : {"ParameterError", "ScenarioError", "OutputError"})
    m.attr(name).attr("__module__") = "ntrailer";
}

}  // namespace ntrailer_python
