// validate <=> simulate, differentially: the input is a scenario text. A refusal must be a
// ScenarioError of one line; an accepted scenario must have a period count the run can hold and
// must run (run_scenario, cut to a small budget of RK4 work so that each execution stays fast)
// without an exception and with only finite numbers in its log and summary.
#include "../tests/io/finite_run.hpp"
#include "fuzz_invariants.hpp"

#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

namespace {

/// RK4 steps x (N + 3) one execution may spend; a longer run is cut to the periods that fit.
constexpr double kWorkBudget = 2e4;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ntrailer;
  const std::string text(reinterpret_cast<const char*>(data), size);
  Scenario sc;
  try {
    sc = parse_scenario(text, "fuzz");
  } catch (const ScenarioError& e) {
    const char* m = e.what();
    if (*m == '\0' || std::strchr(m, '\n') != nullptr) fuzz::breach("error message not one line");
    return 0;
  }

  const long periods = sc.simulation.periods();
  if (periods < 1 || !(double(periods) * sc.simulation.substeps <= kMaxIntegrationSteps))
    fuzz::breach("accepted a period count outside [1, kMaxIntegrationSteps / substeps]");
  const double per_period = double(sc.simulation.substeps) * double(sc.trailer_count() + 3);
  if (per_period > kWorkBudget) return 0;
  const long fit = long(kWorkBudget / per_period);
  if (periods > fit) sc.simulation.duration = double(fit) * sc.simulation.control_period;

  RunResult r;
  try {
    r = run_scenario(sc);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "run_scenario threw: %s\n", e.what());
    fuzz::breach("an accepted scenario did not run");
  }
  const std::string bad = test::first_non_finite(r);
  if (!bad.empty()) {
    std::fprintf(stderr, "%s\n", bad.c_str());
    fuzz::breach("an accepted scenario wrote a non-finite number");
  }
  return 0;
}
