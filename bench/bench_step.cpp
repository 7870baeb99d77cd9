// The control step (CascadedVfoController::step) for N = 1..100, double and float, N fixed at
// compile time and given at run time, next to its trig floor (bench_common.hpp).
#include "bench_common.hpp"

#include <string>
#include <utility>

namespace ntrailer::bench {
namespace {

// E2A mid-manoeuvre: the last trailer at (0.3, 0.4), heading 0.5 rad, parking at (0, -0.7, 0).
template <typename Scalar, int N>
void step_set_point(benchmark::State& state, int n) {
  CascadedVfoController<Scalar, N> controller(e2a_vehicle<Scalar, N>(n), e2a_controller<Scalar>());
  const ReferenceSample<Scalar> ref = ReferenceSample<Scalar>::set_point(0, Scalar(-0.7), 0);
  Posture<Scalar> q{Scalar(0.5), Scalar(0.3), Scalar(0.4)};
  JointVector<Scalar, N> beta = sample_joints<Scalar, N>(n);
  long ok = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    benchmark::DoNotOptimize(beta.data());
    benchmark::ClobberMemory();
    const ControlOutput<Scalar> out = controller.step(ref, q, beta);
    benchmark::DoNotOptimize(out.command);
    ok += out.status == ControlStatus::ok;
  }
  // Long float chains overflow (|u_0| grows like (L / L_h)^N): the step then reports
  // numerical_failure after the same work. "ok" is the fraction of steps that gave a command.
  state.counters["ok"] = double(ok) / double(state.iterations());
}

// E4 tracking: the eight's sample at t = 20 s, the last trailer 5 cm off it.
template <typename Scalar, int N>
void step_tracking(benchmark::State& state, int n) {
  ControllerParams<Scalar> params;
  params.vfo.task = Task::tracking;
  params.vfo.sigma = -1;
  params.vfo.epsilon = Scalar(0.02);
  CascadedVfoController<Scalar, N> controller(e2a_vehicle<Scalar, N>(n), params);
  ReferenceSampler<Scalar> sampler(LissajousTrajectory<Scalar>{}, Scalar(-1));
  const ReferenceSample<Scalar> ref = sampler.sample(Scalar(20));
  Posture<Scalar> q{ref.posture.theta + Scalar(0.1), ref.posture.x + Scalar(0.03),
                    ref.posture.y - Scalar(0.04)};
  JointVector<Scalar, N> beta = sample_joints<Scalar, N>(n);
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    benchmark::DoNotOptimize(beta.data());
    benchmark::ClobberMemory();
    const ControlOutput<Scalar> out = controller.step(ref, q, beta);
    benchmark::DoNotOptimize(out.command);
  }
}

template <typename Scalar>
void step_floor(benchmark::State& state, int n) {
  // The step's own trig inputs: beta_1..beta_N and theta_N; atan2 of h*, sqrt of ||e*||^2.
  std::vector<Scalar> angles(n + 1);
  const JointVector<Scalar, kDynamic> beta = sample_joints<Scalar, kDynamic>(n);
  for (int i = 0; i < n; ++i) angles[i] = beta[i];
  angles[n] = Scalar(0.5);
  Scalar y = Scalar(-1.1), x = Scalar(-0.3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(angles.data());
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(y);
    benchmark::ClobberMemory();
    benchmark::DoNotOptimize(trig_floor(angles.data(), n + 1, y, x));
  }
}

template <typename Scalar>
const char* scalar_name() {
  return sizeof(Scalar) == sizeof(double) ? "double" : "float";
}

template <typename Scalar, int N>
void register_fixed() {
  benchmark::RegisterBenchmark(
      (std::string("step/") + scalar_name<Scalar>() + "/fixed/N:" + std::to_string(N)).c_str(),
      [](benchmark::State& s) { step_set_point<Scalar, N>(s, N); });
}

template <typename Scalar, int... Ns>
void register_fixed_all(std::integer_sequence<int, Ns...>) {
  (register_fixed<Scalar, Ns>(), ...);
}

template <typename Scalar>
void register_scalar() {
  register_fixed_all<Scalar>(std::integer_sequence<int, 1, 2, 3, 5, 10, 20, 50, 100>{});
  for (const int n : kTrailerCounts) {
    const std::string suffix =
        std::string(scalar_name<Scalar>()) + "/dynamic/N:" + std::to_string(n);
    benchmark::RegisterBenchmark(("step/" + suffix).c_str(), [n](benchmark::State& s) {
      step_set_point<Scalar, kDynamic>(s, n);
    });
    benchmark::RegisterBenchmark(
        (std::string("floor/") + scalar_name<Scalar>() + "/N:" + std::to_string(n)).c_str(),
        [n](benchmark::State& s) { step_floor<Scalar>(s, n); });
  }
  benchmark::RegisterBenchmark(
      (std::string("step_tracking/") + scalar_name<Scalar>() + "/fixed/N:3").c_str(),
      [](benchmark::State& s) { step_tracking<Scalar, 3>(s, 3); });
}

[[maybe_unused]] const bool registered = [] {
  register_scalar<double>();
  register_scalar<float>();
  return true;
}();

}  // namespace
}  // namespace ntrailer::bench
