// The joint-limit guard (joint_guard.hpp) for the paper's 3-trailer vehicle at beta_max = 1 rad:
// a guarded step in task mode next to the plain step (what the guard adds per period), and one
// release rollout, the worst-case step of a pull-up (one every release_check_interval).
#include "bench_common.hpp"

#include <ntrailer/guard/joint_guard.hpp>

#include <vector>

namespace ntrailer::bench {
namespace {

Vehicle<double, 3> limited_vehicle() {
  const TractorParams<double> tractor{0.0293, 0.15, 6};
  std::vector<TrailerParams<double>> trailers(3, {0.229, 0.048, 1.0});
  return Vehicle<double, 3>(tractor, trailers);
}

// E2A mid-manoeuvre, as step/ in bench_step.cpp, through the guard.
void guarded_step(benchmark::State& state) {
  JointLimitedController<double, 3> controller(limited_vehicle(), e2a_controller<double>(),
                                               JointGuardParams<double>{});
  const ReferenceSample<double> ref = ReferenceSample<double>::set_point(0, -0.7, 0);
  Posture<double> q{0.5, 0.3, 0.4};
  JointVector<double, 3> beta = sample_joints<double, 3>(3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    benchmark::DoNotOptimize(beta.data());
    benchmark::ClobberMemory();
    const ControlOutput<double> out = controller.step(ref, q, beta);
    benchmark::DoNotOptimize(out.command);
  }
}

// A straight chain on E2A's approach axis, 1.5 m ahead of the goal: the rollout backs in and
// parks (the longest kind of rollout that succeeds). Counter: the model steps it simulates.
void release_rollout(benchmark::State& state) {
  JointLimitedController<double, 3> controller(limited_vehicle(), e2a_controller<double>(),
                                               JointGuardParams<double>{});
  const ReferenceSample<double> ref = ReferenceSample<double>::set_point(0, -0.7, 0);
  const Posture<double> q{0, 0.8, 0};
  const JointVector<double, 3> beta = JointVector<double, 3>::Zero();
  long feasible = 0;
  for (auto _ : state) feasible += controller.rollout_feasible(ref, q, beta);
  state.counters["feasible"] = double(feasible) / double(state.iterations());
}

[[maybe_unused]] const bool registered = [] {
  benchmark::RegisterBenchmark("guard/step/double/fixed/N:3", guarded_step);
  benchmark::RegisterBenchmark("guard/release_rollout/double/fixed/N:3", release_rollout)
      ->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace
}  // namespace ntrailer::bench
