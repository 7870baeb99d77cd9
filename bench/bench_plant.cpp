// The plant: one RK4 step of Eq. 10, and the closed loop of E4 (70 s, T_p = 10 ms, 10 RK4
// substeps) as simulated seconds per wall second, each next to its trig floor.
#include "bench_common.hpp"

#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/simulation.hpp>
#include <ntrailer/io/scenario.hpp>

#include <string>

namespace ntrailer::bench {
namespace {

constexpr int kStages = 4;  // RK4

template <typename Scalar, int N>
void rk4(benchmark::State& state) {
  const Vehicle<Scalar, N> v = e2a_vehicle<Scalar, N>(3);
  StateVector<Scalar, N> q(6);
  q << Scalar(0.1), Scalar(-0.2), Scalar(0.15), Scalar(0.5), Scalar(0.3), Scalar(0.4);
  const StateVector<Scalar, N> q0 = q;
  Rk4Workspace<Scalar, N> work(3);
  const Velocity<Scalar> u0{Scalar(0.2), Scalar(-0.1)};
  long k = 0;
  for (auto _ : state) {
    rk4_step(v, q, u0, Scalar(0.001), work);
    benchmark::DoNotOptimize(q.data());
    if (++k == 1000) {  // stay near the same configuration
      q = q0;
      k = 0;
    }
  }
}

// The sines and cosines of one RK4 step: (N + 1) pairs per stage (beta_1..beta_N, theta_N).
template <typename Scalar>
void rk4_floor(benchmark::State& state) {
  Scalar angles[4] = {Scalar(0.1), Scalar(-0.2), Scalar(0.15), Scalar(0.5)};
  for (auto _ : state) {
    Scalar acc = 0;
    for (int s = 0; s < kStages; ++s) {
      benchmark::DoNotOptimize(angles);
      benchmark::ClobberMemory();
      acc += trig_floor_pairs(angles, 4);
    }
    benchmark::DoNotOptimize(acc);
  }
}

struct E4 {
  Scenario sc = load_scenario("e4");
};
const E4& e4() {
  static const E4 e;
  return e;
}

// The closed loop as simulate_closed_loop runs it, with an observer that keeps nothing.
template <typename Scalar, int N>
void closed_loop_e4(benchmark::State& state) {
  const Scenario& sc = e4().sc;
  const int n = sc.trailer_count();
  const Vehicle<Scalar, N> plant = convert_vehicle<Scalar, N>(sc.vehicle());
  const Vehicle<Scalar, N> model = convert_vehicle<Scalar, N>(sc.controller_model());
  ControllerParams<Scalar> params;
  params.vfo.task = sc.controller.vfo.task;
  params.vfo.k_a = Scalar(sc.controller.vfo.k_a);
  params.vfo.k_p = Scalar(sc.controller.vfo.k_p);
  params.vfo.eta = Scalar(sc.controller.vfo.eta);
  params.vfo.sigma = Scalar(sc.controller.vfo.sigma);
  params.vfo.epsilon = Scalar(sc.controller.vfo.epsilon);
  params.w = Scalar(sc.controller.w);
  params.delta = Scalar(sc.controller.delta);
  SimulationParams<Scalar> sim{Scalar(sc.simulation.duration), Scalar(sc.simulation.control_period),
                               sc.simulation.substeps};
  const StateVector<Scalar, N> q0 = sc.initial_state().template cast<Scalar>();
  const auto* lissajous = std::get_if<LissajousTrajectory<double>>(&sc.reference);
  const LissajousTrajectory<Scalar> curve{
      Scalar(lissajous->ax), Scalar(lissajous->ay), Scalar(lissajous->wx), Scalar(lissajous->wy),
      Scalar(lissajous->px), Scalar(lissajous->py), Scalar(lissajous->cx), Scalar(lissajous->cy)};
  Scalar final_x = 0;
  for (auto _ : state) {
    CascadedVfoController<Scalar, N> controller(model, params);
    ReferenceSampler<Scalar> reference(curve, params.vfo.sigma);
    StateVector<Scalar, N> q = q0;
    long instants = 0;
    simulate_closed_loop(plant, controller, reference, sim, q,
                         [&](const SimulationSample<Scalar, N>&) { ++instants; });
    benchmark::DoNotOptimize(instants);
    final_x = q[n + 1];
  }
  state.counters["periods"] = double(sim.periods());
  state.counters["final_x_N"] = double(final_x);
  (void)n;
}

// The floor of one E4 control period: 4 stages x substeps RK4 derivatives, each N + 1 sine-cosine
// pairs, plus the step's floor (N + 1 pairs, one atan2, one sqrt).
template <typename Scalar>
void closed_loop_floor(benchmark::State& state) {
  const int substeps = e4().sc.simulation.substeps;
  Scalar angles[4] = {Scalar(0.1), Scalar(-0.2), Scalar(0.15), Scalar(0.5)};
  for (auto _ : state) {
    Scalar acc = 0;
    for (int s = 0; s < kStages * substeps; ++s) {
      benchmark::DoNotOptimize(angles);
      benchmark::ClobberMemory();
      acc += trig_floor_pairs(angles, 4);
    }
    benchmark::DoNotOptimize(angles);
    benchmark::ClobberMemory();
    acc += trig_floor(angles, 4, Scalar(-1.1), Scalar(-0.3));
    benchmark::DoNotOptimize(acc);
  }
}

[[maybe_unused]] const bool registered = [] {
  benchmark::RegisterBenchmark("rk4/double/fixed/N:3", rk4<double, 3>);
  benchmark::RegisterBenchmark("rk4/double/dynamic/N:3", rk4<double, kDynamic>);
  benchmark::RegisterBenchmark("rk4/float/fixed/N:3", rk4<float, 3>);
  benchmark::RegisterBenchmark("rk4_floor/double/N:3", rk4_floor<double>);
  benchmark::RegisterBenchmark("rk4_floor/float/N:3", rk4_floor<float>);
  benchmark::RegisterBenchmark("closed_loop_e4/double/fixed", closed_loop_e4<double, 3>)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("closed_loop_e4/double/dynamic", closed_loop_e4<double, kDynamic>)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("closed_loop_e4/float/fixed", closed_loop_e4<float, 3>)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("closed_loop_floor/double/period", closed_loop_floor<double>)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("closed_loop_floor/float/period", closed_loop_floor<float>)
      ->Unit(benchmark::kMicrosecond);
  return true;
}();

}  // namespace
}  // namespace ntrailer::bench
