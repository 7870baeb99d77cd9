// ntrailer._ntrailer: the joint-limit guard and its pull-up recovery (docs/joint-guard.md).
#include "bindings.hpp"

namespace ntrailer_python {

void bind_guard(py::module_& m) {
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
                     "[s] between rollouts")
      .def_property(
          "mode", [](const GuardParams& p) { return std::string(nt::to_string(p.law)); },
          [](GuardParams& p, const std::string& v) {
            if (v != "scale" && v != "filter")
              throw py::value_error("mode must be scale or filter (got '" + v + "')");
            p.law = v == "filter" ? nt::JointGuardLaw::filter : nt::JointGuardLaw::scale;
          },
          "the guard's law: 'scale' (k_g u_0) or 'filter' (the joint-limit filter)")
      .def_readwrite("filter_rate", &GuardParams::filter_rate, "mode filter: alpha [1/s]")
      .def_readwrite("filter_turn_length", &GuardParams::filter_turn_length,
                     "mode filter: l [m] of the cost (l d omega_N)^2 + (d v_N)^2");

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
         const py::object& reserve) {
        require_size(beta, v.trailer_count(), "beta");
        // None: the C++ function's own default reserve.
        const nt::JointGuardFactor<double> g =
            reserve.is_none() ? nt::joint_guard_factor(v, beta, nt::Velocity<double>(u), period)
                              : nt::joint_guard_factor(v, beta, nt::Velocity<double>(u), period,
                                                       reserve.cast<double>());
        return py::make_tuple(g.factor, g.limiting_joint);
      },
      "vehicle"_a, "beta"_a, "u0"_a, "period"_a, "reserve"_a = py::none(),
      "The guard's (k_g, limiting joint) for command u0 held over period: no joint leaves "
      "|beta_i| <= beta_i,max - reserve in the continuous motion (docs/joint-guard.md).");
}

}  // namespace ntrailer_python
