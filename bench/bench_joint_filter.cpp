// The guard's two laws (joint_guard.hpp) for the comparison study's 3-trailer vehicle with
// |beta_i| <= 0.35 rad, next to the plain step: the step through JointLimitedController with law
// scale (k_g u_0) and with law filter (core/joint_filter.hpp), at three states of a parking:
//   far:     every joint far from its limit (the trig-free test passes: the filter costs O(N)),
//   near:    beta_2 at 0.26 rad, where the command still meets every barrier (the filter's rows
//            and the exact bound, no projection),
//   binding: every joint within 0.01 rad of a limit, folding further (the projection).
// The ratios the target is stated in (filtered / plain step, medians) are in the closing table of
// ntrailer_bench (bench_main.cpp) when both rows ran.
#include "bench_common.hpp"

#include <ntrailer/guard/joint_guard.hpp>

#include <vector>

namespace ntrailer::bench {
namespace {

Vehicle<double, 3> study_vehicle() {
  const TractorParams<double> tractor{0.0293, 0.15, 6};
  std::vector<TrailerParams<double>> trailers(3, {0.229, 0.048, 0.35});
  return Vehicle<double, 3>(tractor, trailers);
}

JointVector<double, 3> joints(int state) {
  JointVector<double, 3> beta;
  if (state == 0) beta << 0.05, -0.04, 0.03;
  if (state == 1) beta << 0.117, 0.259, -0.184;
  if (state == 2) beta << -0.34, 0.34, -0.34;
  return beta;
}

const char* const kStates[] = {"far", "near", "binding"};

void plain_step(benchmark::State& state) {
  CascadedVfoController<double, 3> controller(study_vehicle(), e2a_controller<double>());
  const ReferenceSample<double> ref = ReferenceSample<double>::set_point(0, -0.7, 0);
  Posture<double> q{0.5, 0.3, 0.4};
  JointVector<double, 3> beta = joints(int(state.range(0)));
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    benchmark::DoNotOptimize(beta.data());
    benchmark::ClobberMemory();
    const ControlOutput<double> out = controller.step(ref, q, beta);
    benchmark::DoNotOptimize(out.command);
  }
  state.SetLabel(kStates[state.range(0)]);
}

void guarded_step(benchmark::State& state, JointGuardLaw law) {
  JointGuardParams<double> guard;
  guard.law = law;
  guard.recovery = false;  // the step itself, not a pull-up's rollouts
  JointLimitedController<double, 3> controller(study_vehicle(), e2a_controller<double>(), guard);
  const ReferenceSample<double> ref = ReferenceSample<double>::set_point(0, -0.7, 0);
  Posture<double> q{0.5, 0.3, 0.4};
  JointVector<double, 3> beta = joints(int(state.range(0)));
  double factor = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    benchmark::DoNotOptimize(beta.data());
    benchmark::ClobberMemory();
    const ControlOutput<double> out = controller.step(ref, q, beta);
    benchmark::DoNotOptimize(out.command);
    factor = controller.report().factor;
  }
  state.counters["factor"] = factor;
  state.SetLabel(kStates[state.range(0)]);
}

[[maybe_unused]] const bool registered = [] {
  benchmark::RegisterBenchmark("joint_limits/plain_step/double/fixed/N:3", plain_step)
      ->DenseRange(0, 2);
  benchmark::RegisterBenchmark("joint_limits/scale_step/double/fixed/N:3", [](benchmark::State& s) {
    guarded_step(s, JointGuardLaw::scale);
  })->DenseRange(0, 2);
  benchmark::RegisterBenchmark("joint_limits/filter_step/double/fixed/N:3",
                               [](benchmark::State& s) { guarded_step(s, JointGuardLaw::filter); })
      ->DenseRange(0, 2);
  return true;
}();

}  // namespace
}  // namespace ntrailer::bench
