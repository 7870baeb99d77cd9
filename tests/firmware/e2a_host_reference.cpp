// The host's float build of the firmware's loop (firmware/e2a_parking.hpp): the same code, the
// same float arithmetic (x86-64 SSE and the Cortex-M4F FPU are both IEEE-754 binary32, neither
// contracts to FMA here), only the math library differs. Prints what the firmware prints, plus the
// same run in double so that the comparison can state how far float rounding alone moves the
// result. Exit status 1 if the firmware's constants no longer match scenarios/e2a.yaml.
#include "../../firmware/e2a_parking.hpp"

#include <ntrailer/io/scenario.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <variant>

namespace {

using ntrailer::firmware::E2a;

// Every value the firmware hard-codes, against the scenario file the CLI runs.
bool matches_scenario_file() {
  const ntrailer::Scenario sc = ntrailer::load_scenario("e2a");
  using P = E2a<double>;
  bool ok =
      sc.trailer_count() == ntrailer::firmware::kTrailers &&
      sc.tractor.wheel_radius == P::wheel_radius && sc.tractor.wheel_base == P::wheel_base &&
      sc.tractor.max_wheel_speed == P::max_wheel_speed &&
      sc.controller.vfo.task == ntrailer::Task::set_point && sc.controller.vfo.k_a == P::k_a &&
      sc.controller.vfo.k_p == P::k_p && sc.controller.vfo.eta == P::eta &&
      sc.controller.vfo.sigma == P::sigma && sc.controller.vfo.epsilon == P::epsilon &&
      sc.controller.w == P::w && sc.controller.delta == P::delta && sc.model_lengths.empty() &&
      sc.model_hitch_offsets.empty() && sc.initial_posture.theta == P::theta0 &&
      sc.initial_posture.x == P::x0 && sc.initial_posture.y == P::y0 &&
      sc.simulation.duration == P::duration && sc.simulation.control_period == P::control_period &&
      sc.simulation.substeps == P::substeps;
  for (const auto& t : sc.trailers)
    ok = ok && t.length == P::length && t.hitch_offset == P::hitch_offset;
  for (const double b : sc.initial_beta) ok = ok && b == 0;
  const auto* sp = std::get_if<ntrailer::SetPoint<double>>(&sc.reference);
  ok = ok && sp && sp->posture.theta == P::ref_theta && sp->posture.x == P::ref_x &&
       sp->posture.y == P::ref_y;
  return ok;
}

template <typename Scalar>
void print_floats(const char* name, const Scalar* v, int count) {
  if (sizeof(Scalar) == sizeof(float)) {
    std::printf("%s_bits", name);
    for (int i = 0; i < count; ++i) {
      float f = float(v[i]);
      unsigned int bits = 0;
      std::memcpy(&bits, &f, sizeof f);
      std::printf(" %08x", bits);
    }
    std::printf("\n");
  }
  std::printf("%s_value", name);
  for (int i = 0; i < count; ++i) std::printf(" %.17g", double(v[i]));
  std::printf("\n");
}

}  // namespace

int main() {
  const bool file_ok = matches_scenario_file();
  ntrailer::firmware::NoHooks hooks;
  const auto r = ntrailer::firmware::run_e2a<float>(hooks);
  const auto q_lib = ntrailer::firmware::run_e2a_library<float>();
  const bool library_match = std::memcmp(q_lib.data(), r.q.data(), sizeof(float) * 6) == 0;
  const auto d = ntrailer::firmware::run_e2a<double>(hooks);

  std::printf("ntrailer-host e2a N=3 float\n");
  std::printf("scenario_file_match %d\n", int(file_ok));
  std::printf("valid %d\n", int(r.valid));
  std::printf("instants %ld\n", r.instants);
  std::printf("goal_instant %ld\n", r.goal_instant);
  std::printf("not_ok %ld\n", r.not_ok);
  std::printf("library_match %d\n", int(library_match));
  print_floats("final_error_norm", &r.final_error_norm, 1);
  print_floats("q", r.q.data(), 6);
  std::printf("double_goal_instant %ld\n", d.goal_instant);
  print_floats("double_q", d.q.data(), 6);
  return file_ok && r.valid && library_match ? 0 : 1;
}
