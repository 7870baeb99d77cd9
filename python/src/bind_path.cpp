// ntrailer._ntrailer: waypoint paths (the planner build_path, its limits and plan) and the
// PathFollower behind the Nav2-shaped ControllerInterface (configure, activate, set_plan,
// compute_velocity_command, ...).
#include "bindings.hpp"

#include <optional>

namespace ntrailer_python {

namespace {

using Waypoint = nt::Waypoint<double>;
using Limits = nt::PathLimits<double>;
using Segment = nt::PathSegment<double>;
using Plan = nt::PathPlan<double>;

std::optional<double> optional_number(const py::object& o) {
  if (o.is_none()) return std::nullopt;
  return o.cast<double>();
}

}  // namespace

void bind_path(py::module_& m) {
  py::class_<Waypoint>(m, "Waypoint",
                       "A waypoint for the last trailer's axle midpoint; theta and time optional.")
      .def(py::init([](double x, double y, const py::object& theta, const py::object& time) {
             Waypoint w;
             w.x = x;
             w.y = y;
             w.theta = optional_number(theta);
             w.time = optional_number(time);
             return w;
           }),
           "x"_a = Waypoint{}.x, "y"_a = Waypoint{}.y, "theta"_a = py::none(),
           "time"_a = py::none())
      .def_readwrite("x", &Waypoint::x, "[m]")
      .def_readwrite("y", &Waypoint::y, "[m]")
      .def_readwrite("theta", &Waypoint::theta, "theta_N [rad] here, or None (free)")
      .def_readwrite("time", &Waypoint::time, "[s] since the plan's start, or None")
      .def("__repr__", [](const Waypoint& w) {
        return "Waypoint(x=" + repr_number(w.x) + ", y=" + repr_number(w.y) +
               (w.theta ? ", theta=" + repr_number(*w.theta) : "") +
               (w.time ? ", time=" + repr_number(*w.time) : "") + ")";
      });

  py::class_<Limits>(m, "PathLimits",
                     "The speed profile's limits and the path's cutting rules (controller.path).")
      .def(py::init<>())
      .def_readwrite("max_speed", &Limits::max_speed, "|v_N| [m/s], > 0")
      .def_readwrite("min_speed", &Limits::min_speed, "|v_N| at the segments' ends [m/s]")
      .def_readwrite("max_acceleration", &Limits::max_acceleration, "[m/s^2], > 0")
      .def_readwrite("max_lateral_acceleration", &Limits::max_lateral_acceleration,
                     "kappa v_N^2 [m/s^2], > 0; inf: none")
      .def_readwrite("max_curvature", &Limits::max_curvature, "[1/m], > 0; inf: the vehicle's")
      .def_readwrite("wheel_speed_fraction", &Limits::wheel_speed_fraction, "in (0, 1]")
      .def_readwrite("max_joint_angle", &Limits::max_joint_angle, "[rad], in (0, pi/2]")
      .def_readwrite("cusp_angle", &Limits::cusp_angle, "[rad], in (0, pi)")
      .def_readwrite("resolution", &Limits::resolution, "grid step of the profile [m], > 0")
      .def_readwrite("min_spacing", &Limits::min_spacing, "duplicate waypoints [m], > 0")
      .def_static(
          "check",
          [](const Limits& l) -> py::object {
            const nt::CheckResult c = nt::check_path_limits(l);
            if (c) return py::none();
            return py::str(nt::check_message(c));
          },
          "limits"_a, "Non-raising validation: None when valid, else the error message.");

  py::class_<Segment>(m, "PathSegment", "One segment of a plan: one motion strategy, end to end.")
      .def_readonly("sigma", &Segment::sigma, "+1 forward, -1 backward")
      .def_readonly("first_waypoint", &Segment::first_waypoint)
      .def_readonly("last_waypoint", &Segment::last_waypoint, "the cusp or the goal")
      .def_readonly("start", &Segment::start)
      .def_readonly("end", &Segment::end, "the set-point at the cusp or goal (Eq. 13)")
      .def_readonly("max_speed", &Segment::max_speed, "[m/s]")
      .def_readonly("max_curvature", &Segment::max_curvature, "[1/m]")
      .def_property_readonly(
          "length", [](const Segment& s) { return s.trajectory.length(); }, "[m]")
      .def_property_readonly(
          "duration", [](const Segment& s) { return s.trajectory.duration(); }, "[s]")
      .def(
          "evaluate", [](const Segment& s, double t) { return s.trajectory.evaluate(t); }, "t"_a,
          "The segment's reference curve at t [s] since its start.");

  py::class_<Plan>(m, "PathPlan", "A built plan: waypoints, limits and segments.")
      .def_readonly("waypoints", &Plan::waypoints)
      .def_readonly("limits", &Plan::limits)
      .def_readonly("segments", &Plan::segments)
      .def_readonly("timed", &Plan::timed, "the waypoints' own times set the time laws")
      .def_property_readonly("length", &Plan::length, "[m]")
      .def_property_readonly("duration", &Plan::duration, "[s] without settling at the cusps");

  m.def(
      "build_path",
      [](const std::vector<Waypoint>& waypoints, double first_sigma, const Limits& limits,
         const Vehicle& model) { return nt::build_path(waypoints, first_sigma, limits, model); },
      "waypoints"_a, "first_sigma"_a, "limits"_a, "model"_a,
      "Plans the path for the controller's model; the first segment runs with first_sigma, each "
      "cusp flips it. Raises ParameterError for a path the vehicle cannot follow.");

  using FollowerParams = nt::PathFollowerParams;
  py::class_<FollowerParams>(m, "PathFollowerParams",
                             "Everything a PathFollower is tuned with, besides its model.")
      .def(py::init<>())
      .def_readwrite("tractor_guidance", &FollowerParams::tractor_guidance,
                     "guide the tractor on segments that run against Eq. 36")
      .def_readwrite("controller", &FollowerParams::controller)
      .def_readwrite("first_sigma", &FollowerParams::first_sigma, "-1 or +1")
      .def_readwrite("limits", &FollowerParams::limits)
      .def_readwrite("settle_timeout", &FollowerParams::settle_timeout, "[s], > 0")
      .def_static(
          "check",
          [](const FollowerParams& p) -> py::object {
            const nt::CheckResult c = nt::check_path_follower(p);
            if (c) return py::none();
            return py::str(nt::check_message(c));
          },
          "params"_a, "Non-raising validation: None when valid, else the error message.");

  using Command = nt::VelocityCommand;
  py::class_<Command>(m, "VelocityCommand", "The tractor's command and what produced it.")
      .def_readonly("status", &Command::status)
      .def_readonly("omega", &Command::omega, "omega_0 [rad/s]")
      .def_readonly("v", &Command::v, "v_0 [m/s]")
      .def_readonly("mode", &Command::mode)
      .def_readonly("segment", &Command::segment, "-1 without a plan");

  using Progress = nt::Progress;
  py::class_<Progress>(m, "Progress", "Progress along the plan.")
      .def_readonly("mode", &Progress::mode)
      .def_readonly("segment", &Progress::segment)
      .def_readonly("segment_count", &Progress::segment_count)
      .def_readonly("cusps_passed", &Progress::cusps_passed)
      .def_readonly("cusp_timeouts", &Progress::cusp_timeouts)
      .def_readonly("distance_done", &Progress::distance_done, "[m]")
      .def_readonly("length", &Progress::length, "[m]")
      .def_readonly("distance_to_goal", &Progress::distance_to_goal, "[m]")
      .def_readonly("position_error", &Progress::position_error, "||e*|| [m]")
      .def_readonly("goal_reached", &Progress::goal_reached);

  using Step = nt::PathStep;
  py::class_<Step>(m, "PathStep", "What one PathFollower.step produced.")
      .def_readonly("control", &Step::control)
      .def_readonly("reference", &Step::reference)
      .def_readonly("mode", &Step::mode)
      .def_readonly("segment", &Step::segment)
      .def_readonly("sigma", &Step::sigma)
      .def_readonly("segment_time", &Step::segment_time, "[s]")
      .def_readonly("distance", &Step::distance, "[m]")
      .def_readonly("guidance", &Step::guidance);

  using Update = nt::PlanUpdate;
  py::class_<Update>(m, "PlanUpdate", "What PathFollower.update_plan did with a new plan.")
      .def_readonly("kept_progress", &Update::kept_progress,
                    "carried on where the tracked point meets the new plan")
      .def_readonly("segment", &Update::segment, "the new plan's segment the follower is on")
      .def_readonly("offset", &Update::offset,
                    "distance from the tracked point to the new plan [m]")
      .def_readonly("segment_time", &Update::segment_time,
                    "time on that segment's time law where the follower resumes [s]")
      .def_readonly("settling", &Update::settling, "still holding the cusp's (or goal's) set-point")
      .def_readonly("start_speed", &Update::start_speed,
                    "|v_N| the first segment was rebuilt to start at [m/s], 0 if not");

  using Follower = nt::PathFollower;
  py::class_<Follower>(m, "PathFollower",
                       "Follows a waypoint path with cusps (ControllerInterface, Nav2's life "
                       "cycle: configure, activate, set_plan, compute_velocity_command).")
      .def(py::init<>(), "Unconfigured; configure() before use.")
      .def(py::init<const Vehicle&, const FollowerParams&>(), "model"_a, "params"_a,
           "Configured (inactive); raises ParameterError for bad parameters.")
      .def("configure", &Follower::configure, "parameters"_a,
           "Named parameters (ROS 2 style: a number or a list of numbers each); raises "
           "ParameterError for an unknown or bad one.")
      .def("activate", &Follower::activate)
      .def("deactivate", &Follower::deactivate)
      .def("cleanup", &Follower::cleanup)
      .def(
          "set_plan", [](Follower& f, const std::vector<Waypoint>& plan) { f.set_plan(plan); },
          "plan"_a, "Replaces the plan (waypoints); raises ParameterError for a bad one.")
      .def(
          "start", [](Follower& f, const std::vector<Waypoint>& plan) { f.start(plan); }, "plan"_a,
          "Activates and sets the plan.")
      .def(
          "update_plan",
          [](Follower& f, const std::vector<Waypoint>& plan) { return f.update_plan(plan); },
          "plan"_a,
          "A replanned path: carries on where the tracked point meets it (a planner's same plan "
          "again changes the commands only by rounding) instead of restarting its speed "
          "profile; raises ParameterError for a bad plan and keeps the old one.")
      .def(
          "compute_velocity_command",
          [](Follower& f, py::handle estimate, const Eigen::Ref<const VectorX>& beta, double t) {
            if (f.model()) require_size(beta, f.model()->trailer_count(), "beta");
            return f.compute_velocity_command(posture_from(estimate), beta, t);
          },
          "estimate"_a, "beta"_a, "time"_a)
      .def(
          "step",
          [](Follower& f, double t, py::handle q_N, const Eigen::Ref<const VectorX>& beta) {
            if (f.model()) require_size(beta, f.model()->trailer_count(), "beta");
            return f.step(t, posture_from(q_N), beta);
          },
          "t"_a, "q_N"_a, "beta"_a, "The real-time step (zero command when not active).")
      .def("progress", &Follower::progress)
      .def("is_goal_reached", &Follower::is_goal_reached)
      .def("reset", &Follower::reset, "Restarts the current plan from its first segment.")
      .def("set_speed_limit", &Follower::set_speed_limit, "fraction"_a,
           "A share of max_speed in (0, 1] for the next set_plan.")
      .def_property_readonly("mode", &Follower::mode)
      .def_property_readonly("plan", &Follower::plan)
      .def_property_readonly("params", &Follower::params)
      .def_property_readonly("model", &Follower::model, "the model, or None when unconfigured");
}

}  // namespace ntrailer_python
