#include <ntrailer/io/run.hpp>

#include <ntrailer/core/simulation.hpp>
#include <ntrailer/io/recorder.hpp>
#include <ntrailer/io/run_controllers.hpp>
#include <ntrailer/testbed/testbed.hpp>

#include <algorithm>
#include <variant>

namespace ntrailer {

int TrajectoryTable::column(const std::string& name) const noexcept {
  const auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? -1 : int(it - columns.begin());
}

std::vector<double> TrajectoryTable::column_values(const std::string& name) const {
  const int c = column(name);
  std::vector<double> v;
  if (c < 0) return v;
  v.reserve(rows());
  for (std::size_t r = 0; r < rows(); ++r) v.push_back(at(r, c));
  return v;
}

namespace {

using RunController =
    std::variant<CascadeLoopController, GuardedCascadeLoopController, PathLoopController>;

// The scenario's controller: the path follower for a path, else the cascade with its reference;
// with joint limits either inside the joint guard.
RunController make_controller(const Scenario& sc) {
  const Vehicle<double> model = sc.controller_model();
  const bool limited = sc.has_joint_limits();
  if (sc.path) {
    // The loader refuses the pull-up with a path (resolve_scenario); the guard's factor remains.
    if (limited) return PathLoopController(model, sc.path->follower, sc.path->plan, sc.joint_guard);
    return PathLoopController(model, sc.path->follower, sc.path->plan);
  }
  if (limited)
    return GuardedCascadeLoopController(model, sc.controller, sc.joint_guard, sc.reference);
  return CascadeLoopController(model, sc.controller, sc.reference);
}

}  // namespace

RunResult run_scenario(const Scenario& sc) {
  const Vehicle<double> plant = sc.vehicle();
  StateVector<double, kDynamic> q = sc.initial_state();
  RunRecorder recorder(sc);
  RunController controller = make_controller(sc);
  std::visit(
      [&](auto& ctrl) {
        if (!sc.testbed.any_enabled()) {
          simulate_closed_loop(plant, ctrl, sc.simulation, q,
                               [&](const SimulationSample<double, kDynamic>& x,
                                   const RunStep& step) { recorder.record(x, step); });
          return;
        }
        // The twin: the same controller fed the true posture (and the same measured joints) at
        // the same instants, so that omega_0 - omega_0(twin) is the part of the command caused
        // by the feedback error (estimation, camera noise). It keeps its own memory (theta_a,
        // guard, path phase).
        auto twin = ctrl;
        const int n = sc.trailer_count();
        simulate_testbed(
            plant, ctrl, sc.simulation, sc.testbed, q,
            [&](const TestbedSample<double, kDynamic>& x, const RunStep& step) {
              const Posture<double> truth{x.base.q[n], x.base.q[n + 1], x.base.q[n + 2]};
              const RunStep t = twin.step(x.base.t, truth, x.beta_measured);
              recorder.record(x, step, t.control);
            });
      },
      controller);
  return recorder.finish(q);
}

}  // namespace ntrailer
