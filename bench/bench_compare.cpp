// The comparators' control steps (compare/lqr.hpp, compare/pure_pursuit.hpp) for the paper's
// 3-trailer vehicle on E4's eight backward, next to the cascade's tracking step on the same
// instants: the per-step CPU of each, measured in one run. The last trailer runs 3 cm beside the
// reference with straight-ish joints; the instants cycle through the first 40 s (t_k = k T), so
// the LQR looks up a different gain and the pursuit moves its progress point every step.
#include "bench_common.hpp"

#include <ntrailer/compare/lqr.hpp>
#include <ntrailer/compare/pure_pursuit.hpp>

#include <vector>

namespace ntrailer::bench {
namespace {

constexpr double kPeriod = 0.01;
constexpr int kInstants = 4000;

struct Instants {
  std::vector<Posture<double>> q;
  JointVector<double, kDynamic> beta;
};

Instants eight_instants(const TimedReference& ref) {
  Instants in;
  for (int k = 0; k < kInstants; ++k) {
    Posture<double> p = ref.sample(k * kPeriod).posture;
    p.x += 0.03;
    p.theta += 0.05;
    in.q.push_back(p);
  }
  in.beta = sample_joints<double, kDynamic>(3);
  return in;
}

template <typename Controller>
void run_steps(benchmark::State& state, Controller& controller, const Instants& in,
               void (*restart)(Controller&)) {
  int k = 0;
  for (auto _ : state) {
    const LoopStep<double> s = controller.step(k * kPeriod, in.q[std::size_t(k)], in.beta);
    benchmark::DoNotOptimize(s.control.command);
    if (++k == kInstants) {
      k = 0;
      restart(controller);
    }
  }
}

TimedReference eight() {
  return TimedReference(Reference<double>(LissajousTrajectory<double>{}), -1);
}

void lqr_step(benchmark::State& state) {
  const TimedReference ref = eight();
  LqrController lqr(e2a_vehicle<double, kDynamic>(3), LqrParams{}, ref, kPeriod,
                    kInstants * kPeriod);
  run_steps<LqrController>(state, lqr, eight_instants(ref), [](LqrController&) {});
}

void pure_pursuit_step(benchmark::State& state) {
  const TimedReference ref = eight();
  PurePursuitController pp(e2a_vehicle<double, kDynamic>(3), PurePursuitParams{}, ref, kPeriod);
  run_steps<PurePursuitController>(state, pp, eight_instants(ref),
                                   [](PurePursuitController& c) { c.reset(); });
}

// The cascade on the same instants, its reference sampled in the step as the comparators do.
void vfo_step(benchmark::State& state) {
  const TimedReference ref = eight();
  ControllerParams<double> params;
  params.vfo.task = Task::tracking;
  params.vfo.sigma = -1;
  params.vfo.epsilon = 0.02;
  CascadedVfoController<double> vfo(e2a_vehicle<double, kDynamic>(3), params);
  const Instants in = eight_instants(ref);
  int k = 0;
  for (auto _ : state) {
    const ControlOutput<double> out =
        vfo.step(ref.sample(k * kPeriod), in.q[std::size_t(k)], in.beta);
    benchmark::DoNotOptimize(out.command);
    if (++k == kInstants) {
      k = 0;
      vfo.reset();
    }
  }
}

// What the LQR's constructor costs for a 40 s run (the Riccati sweep over 4000 periods).
void lqr_construct(benchmark::State& state) {
  const TimedReference ref = eight();
  const Vehicle<double> v = e2a_vehicle<double, kDynamic>(3);
  for (auto _ : state) {
    LqrController lqr(v, LqrParams{}, ref, kPeriod, kInstants * kPeriod);
    benchmark::DoNotOptimize(lqr.gain(0).data());
  }
}

[[maybe_unused]] const bool registered = [] {
  benchmark::RegisterBenchmark("compare/vfo_step/e4/N:3", vfo_step);
  benchmark::RegisterBenchmark("compare/lqr_step/e4/N:3", lqr_step);
  benchmark::RegisterBenchmark("compare/pure_pursuit_step/e4/N:3", pure_pursuit_step);
  benchmark::RegisterBenchmark("compare/lqr_construct/e4_40s/N:3", lqr_construct)
      ->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace
}  // namespace ntrailer::bench
