// 01_parking: backward parking of a tractor with three off-axle trailers (the set-point task,
// as the paper's E2A), from a scenario written inline. Exits 1 if the vehicle does not park.
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <cstdio>

int main() {
  const ntrailer::Scenario scenario = ntrailer::parse_scenario(R"(
name: 01_parking
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.048}
    - {length: 0.229, hitch_offset: 0.048}
    - {length: 0.229, hitch_offset: 0.048}
controller: {task: set_point, k_a: 2.0, k_p: 1.0, eta: 0.6, sigma: -1, epsilon: 0.01,
             w: 0.0316227766016838, delta: 0.02}
reference:
  set_point: {theta: 0.0, x: -0.7, y: 0.0}     # the bay: last trailer at (-0.7, 0), facing +x
initial: {beta: [0.0, 0.0, 0.0], theta: 0.5, x: 0.3, y: 0.4}
simulation: {duration: 40.0}
)");
  const ntrailer::RunResult run = ntrailer::run_scenario(scenario);
  const ntrailer::RunSummary& s = run.summary;
  if (!s.converged) {
    std::printf("did not park: final ||We|| = %.4f\n", s.final_error_norm);
    return 1;
  }
  double max_beta = 0;
  for (double b : s.max_abs_beta) max_beta = b > max_beta ? b : max_beta;
  std::printf(
      "parked at t = %.2f s, ||We|| = %.4f <= delta, max |beta| = %.3f rad, "
      "%d tractor reversals\n",
      *s.convergence_time, s.final_error_norm, max_beta, s.tractor_reversals);
  return 0;
}
