// ntrailer._ntrailer: the comparator controllers' parameters (controller.type and the blocks
// controller.nmpc, .lqr, .pure_pursuit; compare/params.hpp) and the solver's per-instant report.
#include "bindings.hpp"

#include <ntrailer/io/compare.hpp>
#include <ntrailer/io/metrics.hpp>

#include <optional>
#include <variant>

namespace ntrailer_python {

// A figure of the metrics table as Python gives it: bool, int, float (None when absent) or the
// failure's name (None for a success).
py::object metric_object(const nt::MetricInfo& info, const nt::RunMetrics& m) {
  if (std::holds_alternative<bool nt::RunMetrics::*>(info.member))
    return py::bool_(m.*std::get<bool nt::RunMetrics::*>(info.member));
  if (std::holds_alternative<long nt::RunMetrics::*>(info.member))
    return py::int_(m.*std::get<long nt::RunMetrics::*>(info.member));
  if (std::holds_alternative<nt::Failure nt::RunMetrics::*>(info.member)) {
    const nt::Failure f = m.*std::get<nt::Failure nt::RunMetrics::*>(info.member);
    return f == nt::Failure::none ? py::object(py::none()) : py::object(py::str(nt::to_string(f)));
  }
  const std::optional<double> v = nt::metric_number(info, m);
  return v ? py::object(py::float_(*v)) : py::object(py::none());
}

void bind_compare(py::module_& m) {
  using Np = nt::NmpcParams;
  py::class_<Np>(m, "NmpcParams",
                 "Nonlinear MPC on the full nSNT kinematics (Eq. 10): the keys of a scenario's "
                 "controller.nmpc.")
      .def(py::init<>())
      .def_readwrite("horizon", &Np::horizon, "shooting intervals, integer in [1, 500]")
      .def_readwrite("step", &Np::step, "length of one interval [s], > 0")
      .def_readwrite("rk4_substeps", &Np::rk4_substeps, "RK4 steps per interval, in [1, 100]")
      .def_readwrite("q_position", &Np::q_position, "weight on ||(e_x, e_y)||^2 [1/m^2/s], >= 0")
      .def_readwrite("q_orientation", &Np::q_orientation, "weight on e_theta^2 [1/rad^2/s], >= 0")
      .def_readwrite("q_joint", &Np::q_joint, "weight on ||beta - beta_r||^2 [1/rad^2/s], >= 0")
      .def_readwrite("r_omega", &Np::r_omega, "weight on omega_0^2, >= 0")
      .def_readwrite("r_v", &Np::r_v, "weight on v_0^2, >= 0")
      .def_readwrite("r_domega", &Np::r_domega, "weight on the rate of omega_0, >= 0")
      .def_readwrite("r_dv", &Np::r_dv, "weight on the rate of v_0, >= 0")
      .def_readwrite("terminal_cost", &Np::terminal_cost,
                     "NmpcTerminal: riccati (the linearised model's DARE) or stage")
      .def_readwrite("terminal_weight", &Np::terminal_weight,
                     "stage terminal: this x the stage state weights, >= 0")
      .def_readwrite("max_iterations", &Np::max_iterations, "per solve, integer in [1, 10000]")
      .def_readwrite("max_cpu_time", &Np::max_cpu_time,
                     "CPU budget per solve [s], > 0 (default 1); inf: none")
      .def_readwrite("tolerance", &Np::tolerance, "Ipopt's tol, > 0")
      .def_readwrite("hessian", &Np::hessian, "NmpcHessian: exact or limited_memory")
      .def_readwrite("joint_limit_margin", &Np::joint_limit_margin,
                     "[rad] kept inside each joint limit, >= 0 and below every limit")
      .def_readwrite("solve_every", &Np::solve_every, "re-solve every this many periods, >= 1")
      .def_readwrite("jackknife_limit", &Np::jackknife_limit,
                     "[rad] |beta_i| <= this at every plan node, in (0, pi]; pi: off");

  using Lq = nt::LqrParams;
  py::class_<Lq>(m, "LqrParams",
                 "Time-varying LQR along the reference: the keys of controller.lqr.")
      .def(py::init<>())
      .def_readwrite("q_position", &Lq::q_position, "weight on the position error, >= 0")
      .def_readwrite("q_orientation", &Lq::q_orientation, "weight on e_theta, >= 0")
      .def_readwrite("q_joint", &Lq::q_joint, "weight on each joint's error, >= 0")
      .def_readwrite("r_omega", &Lq::r_omega, "weight on omega_0 - omega_0r, > 0")
      .def_readwrite("r_v", &Lq::r_v, "weight on v_0 - v_0r, > 0")
      .def_readwrite("terminal_weight", &Lq::terminal_weight, "the Riccati end: this x Q, >= 0");

  using Pp = nt::PurePursuitParams;
  py::class_<Pp>(m, "PurePursuitParams",
                 "Regulated pure pursuit for the last trailer: the keys of "
                 "controller.pure_pursuit.")
      .def(py::init<>())
      .def_readwrite("lookahead_time", &Pp::lookahead_time, "distance = this x |v_Nr| [s], > 0")
      .def_readwrite("min_lookahead", &Pp::min_lookahead, "[m], > 0")
      .def_readwrite("max_lookahead", &Pp::max_lookahead, "[m], >= min_lookahead")
      .def_readwrite("regulated_min_radius", &Pp::regulated_min_radius,
                     "[m] below this radius the speed is scaled by r / this; 0: off")
      .def_readwrite("k_along", &Pp::k_along, "gain on the along-track error [1/s], >= 0");

  using Cp = nt::ComparatorParams;
  py::class_<Cp>(m, "ComparatorParams",
                 "controller.type and every comparator's block, kept whichever type runs.")
      .def(py::init<>())
      .def_readwrite("type", &Cp::type, "ControllerType: vfo, nmpc, lqr or pure_pursuit")
      .def_readwrite("path_dwell", &Cp::path_dwell,
                     "[s] the comparators' dwell at each path segment's end, >= 0")
      .def_readwrite("nmpc", &Cp::nmpc)
      .def_readwrite("lqr", &Cp::lqr)
      .def_readwrite("pure_pursuit", &Cp::pure_pursuit);

  using Sr = nt::SolverReport;
  py::class_<Sr>(m, "SolverReport", "How an optimising controller's instant went.")
      .def(py::init<>())
      .def_readonly("status", &Sr::status, "SolverStatus")
      .def_readonly("iterations", &Sr::iterations, "Ipopt iterations of this instant's solve")
      .def_readonly("cost", &Sr::cost, "the optimal (or last) objective value");

  m.def(
      "metric_table",
      [] {
        py::list out;
        for (const nt::MetricInfo& info : nt::metric_table()) {
          py::dict d;
          d["name"] = info.name;
          d["unit"] = info.unit;
          d["meaning"] = info.meaning;
          d["applies"] = info.applies;
          out.append(d);
        }
        return out;
      },
      "The figures of a run, in the order of runs.csv's and comparison.csv's metric columns: "
      "name, unit, meaning and the runs that have it (summary.json's `metrics` holds the same).");
  m.def(
      "success_rule", [] { return std::string(nt::success_rule()); },
      "The one success rule per task kind, in one line (docs/outputs.md, Success).");

  m.def(
      "compare",
      [](py::handle scenarios, py::object controllers, py::handle seeds, py::handle jobs,
         py::object out_dir, bool force) {
        std::vector<nt::Scenario> list;
        for (const py::object& s :
             one_or_list(scenarios, "scenarios", "a scenario (dict, name, path or Scenario)",
                         [](py::handle h) {
                           return PyUnicode_Check(h.ptr()) || PyDict_Check(h.ptr()) ||
                                  py::hasattr(h, "__fspath__") || py::isinstance<nt::Scenario>(h);
                         }))
          list.push_back(to_scenario(s));
        nt::CompareOptions o;
        if (!controllers.is_none()) {
          // Names or ControllerType members, checked as the CLI checks --controllers.
          const std::vector<py::object> items = one_or_list(
              controllers, "controllers", "a controller name or ControllerType", [](py::handle h) {
                // One name or one member; anything else that is not a list or a tuple is one
                // wrong item (named controllers[0]).
                return !PyList_Check(h.ptr()) && !PyTuple_Check(h.ptr());
              });
          if (items.empty())
            throw nt::ScenarioError("controllers", "must name at least one controller", "none");
          std::string text;
          for (std::size_t i = 0; i < items.size(); ++i)
            text += (text.empty() ? "" : ",") +
                    controller_name(items[i], "controllers[" + std::to_string(i) + "]");
          o.controllers = nt::parse_controller_list(text, "controllers");
        }
        o.seeds = int(checked_integer(seeds, 1, nt::kMaxCompareSeeds, "seeds"));
        o.jobs = int(checked_integer(jobs, 0, 1024, "jobs"));
        const std::string dir = out_dir.is_none() ? std::string() : fspath(out_dir);
        if (!dir.empty()) nt::check_comparison_dir(dir, force, "out_dir");
        std::vector<nt::KeptRun> kept;
        nt::CompareResult r;
        {
          py::gil_scoped_release release;
          r = nt::run_comparison(list, o, dir.empty() ? nullptr : &kept);
          if (!dir.empty()) nt::write_comparison(dir, r, kept, true);
        }
        py::list rows;
        for (const nt::CompareRow& row : r.rows) {
          py::dict d;
          d["scenario"] = row.scenario;
          d["controller"] = row.controller;
          d["seed_index"] = row.seed_index;
          d["seed"] = row.seed;
          d["refused"] = row.refused.empty() ? py::object(py::none()) : py::str(row.refused);
          if (row.refused.empty()) {
            for (const nt::MetricInfo& info : nt::metric_table())
              d[info.name] = metric_object(info, row);
          } else {
            // A refused type has no figures: success False, the others None.
            for (const nt::MetricInfo& info : nt::metric_table()) d[info.name] = py::none();
            d["success"] = false;
          }
          rows.append(d);
        }
        return rows;
      },
      "scenarios"_a, "controllers"_a = py::none(), "seeds"_a = 1, "jobs"_a = 1,
      "out_dir"_a = py::none(), "force"_a = false,
      "Runs every scenario with every controller type, as `ntrailer compare` does, and returns "
      "comparison.csv's rows as dicts (refused: the one-line reason a type refused the task, "
      "else None; the figures under metric_table()'s names, failure None for a success). "
      "controllers: names or ControllerType members (default all four); seeds: "
      "noise seeds per scenario with testbed models, the same for every controller; out_dir: "
      "also write the command's files there (comparison.csv, comparison.md, timing.json, "
      "timing.md, runs/), refusing an earlier comparison unless force.");
}

}  // namespace ntrailer_python
