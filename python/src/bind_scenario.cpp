// ntrailer._ntrailer: scenarios (load, parse, to_dict), runs and their outputs.
#include "bindings.hpp"

#include <sstream>

namespace ntrailer_python {

namespace {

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
  r.summary = json_loads(r.summary_text);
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

}  // namespace

}  // namespace ntrailer_python

NTRAILER_BOUND_CLASS(ntrailer_python::SimulationResult)

namespace ntrailer_python {

void bind_scenario(py::module_& m) {
  using Plant = nt::PlantParams;
  py::class_<Plant>(m, "PlantParams",
                    "The plant a run integrates (plant:): kinematic (Eq. 10) or the MuJoCo "
                    "physics plant with its masses, friction and motors (docs/physics.md).")
      .def_property_readonly(
          "model",
          [](const Plant& p) { return p.model == nt::PlantModel::mujoco ? "mujoco" : "kinematic"; },
          "'kinematic' or 'mujoco'")
      .def_property_readonly(
          "integrator",
          [](const Plant& p) {
            return p.integrator == nt::PlantIntegrator::euler ? "euler" : "implicit";
          },
          "'implicit' or 'euler'")
      .def_readonly("timestep", &Plant::timestep, "physics step [s]")
      .def_readonly("tractor_mass", &Plant::tractor_mass, "[kg]")
      .def_readonly("tractor_inertia", &Plant::tractor_inertia, "yaw inertia [kg m^2]")
      .def_readonly("trailer_mass", &Plant::trailer_mass, "[kg]")
      .def_readonly("trailer_inertia", &Plant::trailer_inertia, "yaw inertia [kg m^2]")
      .def_readonly("trailer_masses", &Plant::trailer_masses, "[kg] per trailer, or empty")
      .def_readonly("wheel_mass", &Plant::wheel_mass, "[kg]")
      .def_readonly("friction", &Plant::friction, "wheel-floor friction coefficient")
      .def_readonly("motor_torque", &Plant::motor_torque, "drive torque limit [N m]")
      .def_readonly("motor_speed", &Plant::motor_speed, "drive speed limit [rad/s]; inf: none")
      .def_readonly("motor_gain", &Plant::motor_gain, "drive velocity gain [N m s/rad]")
      .def_readonly("support_offset", &Plant::support_offset, "support ball ahead of the axle [m]")
      .def_readonly("file", &Plant::file, "a user MJCF file, or empty: generated");
  m.def("mujoco_available", &nt::mujoco_available,
        "Whether this build has the MuJoCo physics plant (plant.model: mujoco).");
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
      .def_readonly("model_wheel_radius", &nt::Scenario::model_wheel_radius,
                    "the controller's r [m]; None: the true one")
      .def_readonly("model_wheel_base", &nt::Scenario::model_wheel_base,
                    "the controller's b [m]; None: the true one")
      .def_property_readonly(
          "path",
          [](const nt::Scenario& s) -> py::object {
            if (!s.path) return py::none();
            return py::make_tuple(s.path->follower, s.path->plan);
          },
          "(PathFollowerParams, PathPlan) for controller.task: path, else None")
      .def_readonly("testbed", &nt::Scenario::testbed, "sensors, estimator, actuators, seed")
      .def_readonly("plant", &nt::Scenario::plant, "the plant the run integrates (plant:)")
      .def_readonly("joint_guard", &nt::Scenario::joint_guard)
      .def_readonly("comparator", &nt::Scenario::comparator,
                    "controller.type and the comparators' blocks (ComparatorParams)")
      .def_readonly("warnings", &nt::Scenario::warnings,
                    "what the file asks for that the paper advises against, one line each")
      .def_property_readonly(
          "summary_options",
          [](const nt::Scenario& s) {
            const py::object tree = json_loads(nt::scenario_to_json(s));
            return py::object(tree["summary"]);  // a new reference, not an accessor into `tree`
          },
          "the summary: section, as to_dict()['summary']")
      .def_property_readonly("has_joint_limits", &nt::Scenario::has_joint_limits)
      .def_property_readonly("has_joint_guard", &nt::Scenario::has_joint_guard,
                             "joint limits and a controller inside the joint guard (not NMPC)")
      .def(
          "to_dict", [](const nt::Scenario& s) { return json_loads(nt::scenario_to_json(s)); },
          "The complete, resolved scenario as a dict in the file schema (scenario_to_json): "
          "simulate(scenario.to_dict()) runs the same numbers.")
      .def("to_yaml", &nt::scenario_to_yaml,
           "The complete, resolved scenario as YAML text (what `ntrailer simulate` saves as "
           "scenario.yaml).")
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
  m.def("scenario_to_yaml", &nt::scenario_to_yaml, "scenario"_a,
        "The complete, resolved scenario as YAML text.");
  m.def("scenario_to_json", &nt::scenario_to_json, "scenario"_a,
        "The complete, resolved scenario as JSON text (Scenario.to_dict() parses it).");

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
            nt::write_run(fspath(dir), r.scenario, r.result, overwrite);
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

}  // namespace ntrailer_python
