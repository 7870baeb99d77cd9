// The NMPC comparator's step (NmpcController::step, Ipopt inside) per control instant on E4-like
// backward tracking of the eight, N = 1, 3, 5, exact against limited-memory Hessian. Closed
// loop: each iteration is one step and one plant period, so every solve is warm as in a run.
#include "bench_common.hpp"

#include <ntrailer/compare/nmpc.hpp>

#include <string>

namespace ntrailer::bench {
namespace {

// NMPC at T = 0.05 s (its defaults: 25 intervals of 0.1 s, tol 1e-6) on E4's eight, backward,
// from 3 cm off the reference with beta = 0.
void nmpc_step(benchmark::State& state, int n, NmpcHessian hessian) {
  const Vehicle<double> v = e2a_vehicle<double, kDynamic>(n);
  const TimedReference ref(Reference<double>{LissajousTrajectory<double>{}}, -1);
  NmpcParams params;
  params.hessian = hessian;
  constexpr double kPeriod = 0.05;
  NmpcController c(v, params, ref, kPeriod, 0.1, 0.02);
  const ReferenceSample<double> r0 = ref.sample(0);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n + 3);
  q.tail(3) << r0.posture.theta, r0.posture.x + 0.03, r0.posture.y;
  Rk4Workspace<double, kDynamic> ws(n);
  constexpr int kSubsteps = 5;
  double t = 0;
  long iterations = 0, solved = 0;
  for (auto _ : state) {
    const NmpcStep s = c.step(t, {q[n], q[n + 1], q[n + 2]}, q.head(n));
    state.PauseTiming();
    for (int k = 0; k < kSubsteps; ++k) rk4_step(v, q, s.control.command, kPeriod / kSubsteps, ws);
    t += kPeriod;
    iterations += s.solver.iterations;
    solved +=
        s.solver.status == SolverStatus::solved || s.solver.status == SolverStatus::acceptable;
    state.ResumeTiming();
  }
  state.counters["ipopt_iterations"] = double(iterations) / double(state.iterations());
  state.counters["solved"] = double(solved) / double(state.iterations());
}

[[maybe_unused]] const bool registered = [] {
  for (int n : {1, 3, 5})
    for (NmpcHessian h : {NmpcHessian::exact, NmpcHessian::limited_memory}) {
      const std::string name = std::string("nmpc/step/") +
                               (h == NmpcHessian::exact ? "exact" : "limited_memory") +
                               "/N:" + std::to_string(n);
      benchmark::RegisterBenchmark(name.c_str(),
                                   [n, h](benchmark::State& s) { nmpc_step(s, n, h); })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(100);
    }
  return true;
}();

}  // namespace
}  // namespace ntrailer::bench
