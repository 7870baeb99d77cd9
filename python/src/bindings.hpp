// What every bind_*.cpp of ntrailer._ntrailer shares: the type aliases, the casters of the
// library's enums (Python IntEnums), the guard that keeps a bound object made without __init__
// from being used, the walk over Python objects (depth limit, cycle check) and small helpers.
// Internal to the module; not installed.
#pragma once

#include <ntrailer/compare/params.hpp>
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
#include <ntrailer/io/sweep.hpp>
#include <ntrailer/path/controller_interface.hpp>
#include <ntrailer/path/path.hpp>
#include <ntrailer/path/path_follower.hpp>
#include <ntrailer/reference/reference.hpp>
#include <ntrailer/testbed/actuators.hpp>
#include <ntrailer/testbed/sensors.hpp>
#include <ntrailer/testbed/testbed.hpp>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <typeinfo>
#include <vector>

namespace ntrailer_python {

namespace py = pybind11;
using namespace pybind11::literals;

namespace nt = ntrailer;
using Vehicle = nt::Vehicle<double>;
using Controller = nt::CascadedVfoController<double>;
using Sampler = nt::ReferenceSampler<double>;
using Posture = nt::Posture<double>;
using Vec2 = nt::Vec2<double>;
using Vec3 = nt::Vec3<double>;
using Sample = nt::ReferenceSample<double>;
using Params = nt::ControllerParams<double>;
using VectorX = Eigen::VectorXd;

/// Deepest nesting of dicts and lists a Python value given for a scenario or a sweep may have:
/// deeper (or self-referencing) input is refused with ScenarioError before it reaches the C++
/// parser or Python's json module, whose recursion would exhaust the C stack.
inline constexpr int kMaxPythonNesting = 64;

/// The Python IntEnum class standing for the C++ enum E, created once at import by bind_enums().
template <typename E>
py::object& enum_class() {
  static py::object* e = new py::object();  // lives as long as the interpreter
  return *e;
}

/// The names of E's members in order (index = the underlying value).
template <typename E>
const std::vector<std::string>& enum_names();

/// The Python name of the class bound for T, for messages.
std::string class_name(const std::type_info& type);

/// Throws TypeError when `src` is an instance of T's bound class whose C++ object was never
/// constructed (made by T.__new__(T) without __init__ or __setstate__): pybind11 would
/// otherwise allocate raw memory for it and call the method on that.
void require_initialised(py::handle src, const std::type_info& type);

/// A Python int as an index or a count in [lo, hi]; a bool, a float or anything else is a
/// TypeError, an int out of range a ValueError naming `what`.
long long checked_integer(py::handle value, long long lo, long long hi, const std::string& what);

/// The Python value as JSON text for the library's YAML/JSON parsers: dicts, lists, tuples,
/// numbers, strings, bools, None, numpy scalars and arrays, os.PathLike (as its path). Non-finite
/// floats become YAML's spellings (.nan, .inf) so the loader reports them as it does for a file.
/// Deeper than kMaxPythonNesting or self-referencing input raises ScenarioError
/// "<root>.<path>: is nested more than 64 levels deep" / "...: refers to itself".
std::string python_to_json(py::handle value, const std::string& root);

/// A scenario given as a Scenario, a dict (through the file parser), a built-in name or a file
/// path (str or os.PathLike).
nt::Scenario to_scenario(py::handle arg);

/// The items of an argument that takes one or several: `one(arg)` true (a str, a dict, ...) is a
/// list of that one item (a string is never split into letters); a list or tuple its items;
/// anything else a TypeError "<what>: must be <expected> or a list of them (got <type>)".
std::vector<py::object> one_or_list(py::handle arg, const std::string& what,
                                    const std::string& expected, bool (*one)(py::handle));

/// A controller given by name (str) or as a ControllerType member; else TypeError
/// "<where>: must be a controller name, one of vfo, ... (got <type>)".
std::string controller_name(py::handle value, const std::string& where);

/// A posture given as a Posture or a sequence [theta, x, y].
Posture posture_from(py::handle h);

/// Raises ValueError when `v` does not have `size` entries.
void require_size(const Eigen::Ref<const VectorX>& v, Eigen::Index size, const char* name);

/// Shortest round-trip text of a double, for __repr__.
std::string repr_number(double v);
std::string repr_vec(const Eigen::Ref<const VectorX>& v);

/// os.fspath(path) as a string.
std::string fspath(py::handle path);

/// The JSON text parsed by Python's json module.
py::object json_loads(const std::string& text);

void bind_enums(py::module_& m);
void bind_core(py::module_& m);
void bind_reference(py::module_& m);
void bind_testbed(py::module_& m);
void bind_path(py::module_& m);
void bind_guard(py::module_& m);
void bind_scenario(py::module_& m);
void bind_sweep(py::module_& m);
void bind_compare(py::module_& m);

}  // namespace ntrailer_python

namespace pybind11::detail {

// A library enum <-> its ntrailer IntEnum; accepts the enum, a plain int (not a bool) or a name.
template <typename E>
struct library_enum_caster {
  PYBIND11_TYPE_CASTER(E, const_name("IntEnum"));
  bool load(handle src, bool) {
    const std::vector<std::string>& names = ntrailer_python::enum_names<E>();
    if (PyUnicode_Check(src.ptr())) {
      const std::string s = src.cast<std::string>();
      for (std::size_t i = 0; i < names.size(); ++i)
        if (s == names[i]) {
          value = E(i);
          return true;
        }
      return false;
    }
    if (!PyLong_Check(src.ptr()) || PyBool_Check(src.ptr())) return false;
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(src.ptr(), &overflow);
    if (overflow != 0 || v < 0 || v >= static_cast<long long>(names.size())) {
      PyErr_Clear();
      return false;
    }
    value = E(v);
    return true;
  }
  static handle cast(E e, return_value_policy, handle) {
    return ntrailer_python::enum_class<E>()(static_cast<int>(e)).release();
  }
};

template <>
struct type_caster<ntrailer::ControlStatus> : library_enum_caster<ntrailer::ControlStatus> {};
template <>
struct type_caster<ntrailer::Task> : library_enum_caster<ntrailer::Task> {};
template <>
struct type_caster<ntrailer::GuardMode> : library_enum_caster<ntrailer::GuardMode> {};
template <>
struct type_caster<ntrailer::FollowerMode> : library_enum_caster<ntrailer::FollowerMode> {};
template <>
struct type_caster<ntrailer::Guidance> : library_enum_caster<ntrailer::Guidance> {};
template <>
struct type_caster<ntrailer::OdometrySource> : library_enum_caster<ntrailer::OdometrySource> {};
template <>
struct type_caster<ntrailer::ControllerType> : library_enum_caster<ntrailer::ControllerType> {};
template <>
struct type_caster<ntrailer::NmpcHessian> : library_enum_caster<ntrailer::NmpcHessian> {};
template <>
struct type_caster<ntrailer::NmpcTerminal> : library_enum_caster<ntrailer::NmpcTerminal> {};
template <>
struct type_caster<ntrailer::SolverStatus> : library_enum_caster<ntrailer::SolverStatus> {};

// Every bound class goes through this caster: an instance whose C++ object was never constructed
// raises TypeError instead of being handed to C++ (see require_initialised).
template <typename T>
struct initialised_caster : type_caster_base<T> {
  bool load(handle src, bool convert) {
    ntrailer_python::require_initialised(src, typeid(T));
    return type_caster_base<T>::load(src, convert);
  }
};

}  // namespace pybind11::detail

// Declares the checked caster for a bound class; every py::class_ in the module needs one (the
// test test_hostile.py::test_uninitialised_objects_raise finds one that is missing).
#define NTRAILER_BOUND_CLASS(...)                                       \
  namespace pybind11::detail {                                          \
  template <>                                                           \
  struct type_caster<__VA_ARGS__> : initialised_caster<__VA_ARGS__> {}; \
  }

NTRAILER_BOUND_CLASS(ntrailer::Posture<double>)
NTRAILER_BOUND_CLASS(ntrailer::NmpcParams)
NTRAILER_BOUND_CLASS(ntrailer::LqrParams)
NTRAILER_BOUND_CLASS(ntrailer::PurePursuitParams)
NTRAILER_BOUND_CLASS(ntrailer::ComparatorParams)
NTRAILER_BOUND_CLASS(ntrailer::SolverReport)
NTRAILER_BOUND_CLASS(ntrailer::TractorParams<double>)
NTRAILER_BOUND_CLASS(ntrailer::TrailerParams<double>)
NTRAILER_BOUND_CLASS(ntrailer::Vehicle<double>)
NTRAILER_BOUND_CLASS(ntrailer::SegmentPose<double>)
NTRAILER_BOUND_CLASS(ntrailer::WheelSpeeds<double>)
NTRAILER_BOUND_CLASS(ntrailer::ScaledCommand<double>)
NTRAILER_BOUND_CLASS(ntrailer::VfoParams<double>)
NTRAILER_BOUND_CLASS(ntrailer::VfoMemory<double>)
NTRAILER_BOUND_CLASS(ntrailer::ControllerParams<double>)
NTRAILER_BOUND_CLASS(ntrailer::ControlOutput<double>)
NTRAILER_BOUND_CLASS(ntrailer::CascadedVfoController<double>)
NTRAILER_BOUND_CLASS(ntrailer::SimulationParams<double>)
NTRAILER_BOUND_CLASS(ntrailer::CurvePoint<double>)
NTRAILER_BOUND_CLASS(ntrailer::ReferenceSample<double>)
NTRAILER_BOUND_CLASS(ntrailer::SetPoint<double>)
NTRAILER_BOUND_CLASS(ntrailer::EllipseTrajectory<double>)
NTRAILER_BOUND_CLASS(ntrailer::LissajousTrajectory<double>)
NTRAILER_BOUND_CLASS(ntrailer::LineTrajectory<double>)
NTRAILER_BOUND_CLASS(ntrailer::CircleTrajectory<double>)
NTRAILER_BOUND_CLASS(ntrailer::ReferenceSampler<double>)
NTRAILER_BOUND_CLASS(ntrailer::EstimatorParams<double>)
NTRAILER_BOUND_CLASS(ntrailer::PostureEstimator<double>)
NTRAILER_BOUND_CLASS(ntrailer::VisionParams<double>)
NTRAILER_BOUND_CLASS(ntrailer::JointEncoderParams<double>)
NTRAILER_BOUND_CLASS(ntrailer::WheelEncoderParams<double>)
NTRAILER_BOUND_CLASS(ntrailer::ActuatorParams<double>)
NTRAILER_BOUND_CLASS(ntrailer::WheelDrives<double>)
NTRAILER_BOUND_CLASS(ntrailer::TestbedParams<double>)
NTRAILER_BOUND_CLASS(ntrailer::Waypoint<double>)
NTRAILER_BOUND_CLASS(ntrailer::PathLimits<double>)
NTRAILER_BOUND_CLASS(ntrailer::PathSegment<double>)
NTRAILER_BOUND_CLASS(ntrailer::PathPlan<double>)
NTRAILER_BOUND_CLASS(ntrailer::PathFollowerParams)
NTRAILER_BOUND_CLASS(ntrailer::PathStep)
NTRAILER_BOUND_CLASS(ntrailer::VelocityCommand)
NTRAILER_BOUND_CLASS(ntrailer::Progress)
NTRAILER_BOUND_CLASS(ntrailer::PlanUpdate)
NTRAILER_BOUND_CLASS(ntrailer::PathFollower)
NTRAILER_BOUND_CLASS(ntrailer::JointGuardParams<double>)
NTRAILER_BOUND_CLASS(ntrailer::GuardReport<double>)
NTRAILER_BOUND_CLASS(ntrailer::JointLimitedController<double>)
NTRAILER_BOUND_CLASS(ntrailer::PlantParams)
NTRAILER_BOUND_CLASS(ntrailer::Scenario)
NTRAILER_BOUND_CLASS(ntrailer::BuiltinScenario)
NTRAILER_BOUND_CLASS(ntrailer::SweepPlan)
