// Fuzzes parse_scenario with arbitrary bytes. A bad input must end in a ScenarioError whose
// message is one line; any other exception, crash, sanitizer report or hang is a finding. A
// valid input must build its vehicle, model and controller, and its first control steps must be
// safe.
#include "fuzz_invariants.hpp"

#include <ntrailer/core/simulation.hpp>
#include <ntrailer/io/scenario.hpp>

#include <cstdint>
#include <cstring>
#include <string>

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
  for (const std::string& w : sc.warnings)
    if (w.find('\n') != std::string::npos) fuzz::breach("warning not one line");

  // Valid: everything validated at load must construct without throwing.
  const Vehicle<double> plant = sc.vehicle();
  CascadedVfoController<double> controller(sc.controller_model(), sc.controller);
  ReferenceSampler<double> reference(sc.reference, sc.controller.vfo.sigma);
  StateVector<double, kDynamic> q = sc.initial_state();
  Rk4Workspace<double, kDynamic> work(sc.trailer_count());
  const int n = sc.trailer_count();
  const long steps = std::min<long>(20, sc.simulation.periods());
  for (long k = 0; k <= steps; ++k) {
    const double t = double(k) * sc.simulation.control_period;
    const ReferenceSample<double> r = reference.sample(t);
    const ControlOutput<double> c =
        controller.step(r, Posture<double>{q[n], q[n + 1], q[n + 2]}, q.head(n));
    fuzz::check_step(plant.tractor(), c);
    rk4_step(plant, q, c.command, sc.simulation.control_period, work);
  }
  return 0;
}
