// The physics plant (plant.model: mujoco): its real-time factor for N = 3 at a 1 ms physics
// step, simulated seconds per second of this thread's CPU time, for the plant alone (MuJoCo's
// steps under a constant command) and for the whole closed loop of e4-physics (70 s, the VFO
// controller every 10 ms, the recorder). Target: >= 50 (docs/physics.md).
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/plant/plant.hpp>

#include <benchmark/benchmark.h>

#include <time.h>

#include <string>

namespace ntrailer::bench {
namespace {

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

Scenario e4_physics(bool euler) {
  Scenario sc = load_scenario("e4-physics");
  if (euler) sc.plant.integrator = PlantIntegrator::euler;
  return sc;
}

// 1 s of the plant (100 control periods of 10 physics steps) per iteration.
void physics_plant(benchmark::State& state, bool euler) {
  const Scenario sc = e4_physics(euler);
  const Vehicle<double> v = sc.vehicle();
  const std::string xml = plant_model_xml(v, sc.plant);
  double simulated = 0, cpu = 0;
  for (auto _ : state) {
    state.PauseTiming();
    MujocoPlant plant(v, sc.plant, xml, sc.initial_state());
    Eigen::VectorXd q = sc.initial_state();
    state.ResumeTiming();
    const double t0 = cpu_seconds();
    for (int k = 0; k < 100; ++k) plant.advance(q, Velocity<double>{0.5, -0.1}, 0.01);
    cpu += cpu_seconds() - t0;
    simulated += 1;
    benchmark::DoNotOptimize(q.data());
  }
  state.counters["real_time_factor"] = simulated / cpu;
}

// The whole run of e4-physics (70 s) per iteration.
void physics_closed_loop(benchmark::State& state, bool euler) {
  const Scenario sc = e4_physics(euler);
  double simulated = 0, cpu = 0;
  for (auto _ : state) {
    const double t0 = cpu_seconds();
    RunResult r = run_scenario(sc);
    cpu += cpu_seconds() - t0;
    simulated += sc.simulation.duration;
    benchmark::DoNotOptimize(r.summary.final_error_norm);
  }
  state.counters["real_time_factor"] = simulated / cpu;
}

[[maybe_unused]] const bool registered = [] {
  if (!mujoco_available()) return false;
  for (const bool euler : {false, true}) {
    const std::string integrator = euler ? "euler" : "implicit";
    benchmark::RegisterBenchmark(("physics/plant/" + integrator + "/N:3/dt:1ms").c_str(),
                                 physics_plant, euler)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("physics/e4-physics/" + integrator + "/N:3/dt:1ms").c_str(),
                                 physics_closed_loop, euler)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(3);
  }
  return true;
}();

}  // namespace
}  // namespace ntrailer::bench
