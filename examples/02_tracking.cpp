// 02_tracking: the paper's E4, backward tracking of an eight, run from the built-in scenario;
// writes trajectory.csv and summary.json (as `ntrailer simulate e4 -o DIR`) for plotting.
// Usage: example_02_tracking [DIR] (default 02_tracking). Exits 1 if tracking is not precise.
#include <ntrailer/io/output.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "02_tracking";
  const ntrailer::Scenario e4 = ntrailer::load_scenario("e4");
  const ntrailer::RunResult run = ntrailer::run_scenario(e4);
  ntrailer::write_run(dir, e4, run, /*overwrite=*/true);
  const ntrailer::RunSummary& s = run.summary;
  std::printf("E4: position error <= 1 cm from t = %.2f s; after %.0f s RMS %.3f mm, max %.3f mm\n",
              s.convergence_time.value_or(-1), *s.settling_time, *s.rms_position_error * 1e3,
              *s.max_position_error * 1e3);
  std::printf("wrote %s/trajectory.csv, %s/summary.json\n", dir.c_str(), dir.c_str());
  constexpr double kRmsBound = 1e-3;  // [m]: the paper's E4 tracks to a fraction of a mm
  return s.converged && *s.rms_position_error < kRmsBound ? 0 : 1;
}
