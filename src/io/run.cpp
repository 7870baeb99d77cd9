#include <ntrailer/io/run.hpp>

#include <ntrailer/core/simulation.hpp>
#include <ntrailer/io/recorder.hpp>
#include <ntrailer/io/run_controllers.hpp>
#include <ntrailer/plant/plant.hpp>
#include <ntrailer/testbed/testbed.hpp>

#include <time.h>

#include <algorithm>
#include <optional>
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
    std::variant<CascadeLoopController, GuardedCascadeLoopController, PathLoopController,
                 NmpcLoopController, LqrLoopController, PurePursuitLoopController>;

// The comparators' reference: the path laid out in time (a dwell at each segment end), else the
// scenario's set-point or trajectory with the strategy sigma.
TimedReference timed_reference(const Scenario& sc) {
  if (sc.path) return TimedReference(sc.path->plan, sc.comparator.path_dwell);
  return TimedReference(sc.reference, sc.controller.vfo.sigma);
}

// The scenario's controller: for controller.type vfo the path follower for a path, else the
// cascade with its reference, with joint limits either inside the joint guard; the comparators
// on the timed reference.
RunController make_controller(const Scenario& sc) {
  const Vehicle<double> model = sc.controller_model();
  const bool limited = sc.has_joint_limits();
  const double period = sc.simulation.control_period, w = sc.controller.w,
               delta = sc.controller.delta;
  const std::optional<JointGuardParams<double>> guard =
      limited ? std::optional<JointGuardParams<double>>(sc.joint_guard) : std::nullopt;
  switch (sc.comparator.type) {
    case ControllerType::vfo:
      break;
    case ControllerType::nmpc:
      return NmpcLoopController(model, sc.comparator.nmpc, timed_reference(sc), period, w, delta);
    case ControllerType::lqr: {
      const TimedReference r = timed_reference(sc);
      return LqrLoopController(
          LqrController(model, sc.comparator.lqr, r, period, sc.simulation.duration, w, delta), r,
          guard);
    }
    case ControllerType::pure_pursuit: {
      const TimedReference r = timed_reference(sc);
      return PurePursuitLoopController(
          PurePursuitController(model, sc.comparator.pure_pursuit, r, period, w, delta), r, guard);
    }
  }
  if (sc.path) {
    // The loader refuses the pull-up with a path (resolve_scenario); the guard's factor remains.
    if (limited) return PathLoopController(model, sc.path->follower, sc.path->plan, sc.joint_guard);
    return PathLoopController(model, sc.path->follower, sc.path->plan);
  }
  if (limited)
    return GuardedCascadeLoopController(model, sc.controller, sc.joint_guard, sc.reference);
  return CascadeLoopController(model, sc.controller, sc.reference);
}

// A controller whose steps are timed in this thread's CPU time, each into a reserved slot.
template <class C>
class TimedController {
 public:
  TimedController(C& c, std::vector<double>& out) : c_(c), out_(out) {}
  RunStep step(double t, const Posture<double>& q_N,
               const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept {
    timespec a{}, b{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &a);
    RunStep s = c_.step(t, q_N, beta);
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &b);
    if (out_.size() < out_.capacity())
      out_.push_back(double(b.tv_sec - a.tv_sec) + 1e-9 * double(b.tv_nsec - a.tv_nsec));
    return s;
  }
  const Vehicle<double>& model() const noexcept { return c_.model(); }

 private:
  C& c_;
  std::vector<double>& out_;
};

}  // namespace

RunResult run_scenario(const Scenario& sc, std::vector<double>* step_cpu_seconds) {
  const Vehicle<double> plant = sc.vehicle();
  StateVector<double, kDynamic> q = sc.initial_state();
  // The physics plant, placed at q(0); refused in a build without MuJoCo.
  if (const std::optional<std::string> refusal = plant_refusal(sc.plant, mujoco_available()))
    throw Error(ErrorKind::invalid_input, *refusal);
  std::optional<MujocoPlant> physics;
  if (sc.plant.model == PlantModel::mujoco)
    physics.emplace(plant, sc.plant, plant_model_xml(plant, sc.plant), q);
  RunRecorder recorder(sc);
  RunController controller = make_controller(sc);
  std::visit(
      [&](auto& ctrl) {
        if (step_cpu_seconds) {
          step_cpu_seconds->clear();
          step_cpu_seconds->reserve(std::size_t(sc.simulation.periods()) + 1);
        }
        std::vector<double> unused;
        TimedController<std::decay_t<decltype(ctrl)>> timed(
            ctrl, step_cpu_seconds ? *step_cpu_seconds : unused);
        // The testbed loop on a stepper (the kinematic plant or the physics plant); with every
        // testbed model off it feeds the controller the truth, as the core loop does.
        auto on_testbed = [&](auto& c, auto& stepper, const MujocoPlant* physics) {
          const auto plant_columns = [&] {
            if (physics) recorder.record_plant(physics->state());
          };
          const int n = sc.trailer_count();
          if (!sc.testbed.any_enabled()) {
            simulate_testbed_with(
                plant, stepper, c, sc.simulation, sc.testbed, q,
                [&](const TestbedSample<double, kDynamic>& x, const RunStep& step) {
                  recorder.record(x.base, step);
                  plant_columns();
                });
            return;
          }
          if (!sc.summary.feedback_error) {
            simulate_testbed_with(
                plant, stepper, c, sc.simulation, sc.testbed, q,
                [&](const TestbedSample<double, kDynamic>& x, const RunStep& step) {
                  recorder.record(x, step, nullptr);
                  plant_columns();
                });
            return;
          }
          // The twin: the same controller fed the true posture (and the same measured joints) at
          // the same instants, so that omega_0 - omega_0(twin) is the part of the command caused
          // by the feedback error (estimation, camera noise). It keeps its own memory (theta_a,
          // guard, path phase).
          auto twin = ctrl;
          simulate_testbed_with(
              plant, stepper, c, sc.simulation, sc.testbed, q,
              [&](const TestbedSample<double, kDynamic>& x, const RunStep& step) {
                const Posture<double> truth{x.base.q[n], x.base.q[n + 1], x.base.q[n + 2]};
                const RunStep t = twin.step(x.base.t, truth, x.beta_measured);
                recorder.record(x, step, &t.control);
                plant_columns();
              });
        };
        auto run = [&](auto& c) {
          if (physics) {
            MujocoStepper stepper{*physics};
            on_testbed(c, stepper, &*physics);
            return;
          }
          if (!sc.testbed.any_enabled()) {
            simulate_closed_loop(plant, c, sc.simulation, q,
                                 [&](const SimulationSample<double, kDynamic>& x,
                                     const RunStep& step) { recorder.record(x, step); });
            return;
          }
          KinematicStepper<double, kDynamic> stepper(plant);
          on_testbed(c, stepper, nullptr);
        };
        if (step_cpu_seconds)
          run(timed);
        else
          run(ctrl);
      },
      controller);
  return recorder.finish(q);
}

}  // namespace ntrailer
