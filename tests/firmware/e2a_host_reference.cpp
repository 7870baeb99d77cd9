// The host's float build of the firmware's loops (firmware/e2a_parking.hpp, and with the joint
// guard firmware/e2a_joint_limits.hpp): the same code, the same float arithmetic (x86-64 SSE and
// the Cortex-M4F FPU are both IEEE-754 binary32, neither contracts to FMA here), only the math
// library differs. Prints what the firmware image prints, plus the same run in double so that the
// comparison can state how far float rounding alone moves the result. Exit status 1 if the
// firmware's constants no longer match the scenario file (scenarios/e2a.yaml, or
// scenarios/e2a-joint-limits.yaml).
//   e2a_host_reference                 the plain image's loop
//   e2a_host_reference joint-limits    the guarded image's loop
#include "../../firmware/e2a_joint_limits.hpp"

#include <ntrailer/io/scenario.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <variant>

namespace {

using ntrailer::firmware::E2a;
using ntrailer::firmware::E2aJointLimits;

// Every value the firmware hard-codes for E2A, against the scenario file the CLI runs; the
// duration and the joint limits are compared by the caller.
bool matches_e2a(const ntrailer::Scenario& sc) {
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
      sc.simulation.control_period == P::control_period && sc.simulation.substeps == P::substeps;
  for (const auto& t : sc.trailers)
    ok = ok && t.length == P::length && t.hitch_offset == P::hitch_offset;
  for (const double b : sc.initial_beta) ok = ok && b == 0;
  const auto* sp = std::get_if<ntrailer::SetPoint<double>>(&sc.reference);
  ok = ok && sp && sp->posture.theta == P::ref_theta && sp->posture.x == P::ref_x &&
       sp->posture.y == P::ref_y;
  return ok;
}

bool matches_plain_file() {
  const ntrailer::Scenario sc = ntrailer::load_scenario("e2a");
  bool ok =
      matches_e2a(sc) && sc.simulation.duration == E2a<double>::duration && !sc.has_joint_limits();
  return ok;
}

// E2A's values, the limits, the duration, and the guard exactly as the firmware sets it up.
bool matches_joint_limits_file() {
  const ntrailer::Scenario sc =
      ntrailer::load_scenario(NTRAILER_SCENARIO_DIR "/e2a-joint-limits.yaml");
  bool ok = matches_e2a(sc) && sc.simulation.duration == E2aJointLimits<double>::duration;
  for (const auto& t : sc.trailers) ok = ok && t.joint_limit == E2aJointLimits<double>::joint_limit;
  const ntrailer::JointGuardParams<double>& f = sc.joint_guard;
  const ntrailer::JointGuardParams<double> g =
      ntrailer::firmware::e2a_guarded_setup<double>().guard;
  return ok && f.guard == g.guard && f.recovery == g.recovery &&
         f.control_period == g.control_period && f.block_factor == g.block_factor &&
         f.block_time == g.block_time && f.release_fraction == g.release_fraction &&
         f.pull_up_speed == g.pull_up_speed && f.max_pull_up_time == g.max_pull_up_time &&
         f.pull_up_alignment == g.pull_up_alignment && f.pull_up_gain == g.pull_up_gain &&
         f.pull_up_turn_fraction == g.pull_up_turn_fraction && f.reserve == g.reserve &&
         f.approach_distance == g.approach_distance && f.approach_offset == g.approach_offset &&
         f.predictive_release == g.predictive_release && f.release_horizon == g.release_horizon &&
         f.release_check_interval == g.release_check_interval;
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

template <typename Scalar>
void print_run(const ntrailer::firmware::E2aResult<Scalar>& r) {
  std::printf("valid %d\n", int(r.valid));
  std::printf("instants %ld\n", r.instants);
  std::printf("goal_instant %ld\n", r.goal_instant);
  std::printf("not_ok %ld\n", r.not_ok);
}

int plain() {
  const bool file_ok = matches_plain_file();
  ntrailer::firmware::NoHooks hooks;
  const auto r = ntrailer::firmware::run_e2a<float>(hooks);
  const auto q_lib = ntrailer::firmware::run_e2a_library<float>();
  const bool library_match = std::memcmp(q_lib.data(), r.q.data(), sizeof(float) * 6) == 0;
  const auto d = ntrailer::firmware::run_e2a<double>(hooks);

  std::printf("ntrailer-host e2a N=3 float\n");
  std::printf("scenario_file_match %d\n", int(file_ok));
  print_run(r);
  std::printf("library_match %d\n", int(library_match));
  print_floats("final_error_norm", &r.final_error_norm, 1);
  print_floats("q", r.q.data(), 6);
  std::printf("double_goal_instant %ld\n", d.goal_instant);
  print_floats("double_q", d.q.data(), 6);
  return file_ok && r.valid && library_match ? 0 : 1;
}

int joint_limits() {
  const bool file_ok = matches_joint_limits_file();
  ntrailer::firmware::NoHooks hooks;
  const auto g = ntrailer::firmware::run_e2a_joint_limits<float>(hooks);
  const auto q_lib = ntrailer::firmware::run_e2a_joint_limits_library<float>();
  const bool library_match = std::memcmp(q_lib.data(), g.run.q.data(), sizeof(float) * 6) == 0;
  const auto d = ntrailer::firmware::run_e2a_joint_limits<double>(hooks);

  std::printf("ntrailer-host e2a-joint-limits N=3 float\n");
  std::printf("scenario_file_match %d\n", int(file_ok));
  print_run(g.run);
  std::printf("library_match %d\n", int(library_match));
  std::printf("pull_ups %d\n", g.pull_ups);
  std::printf("timeouts %d\n", g.timeouts);
  std::printf("first_pull_up %ld\n", g.first_pull_up);
  std::printf("resumed %ld\n", g.resumed);
  std::printf("mode_instants %ld %ld %ld %ld\n", g.mode_instants[0], g.mode_instants[1],
              g.mode_instants[2], g.mode_instants[3]);
  std::printf("limited_instants %ld\n", g.limited_instants);
  print_floats("max_abs_beta", g.max_abs_beta, ntrailer::firmware::kTrailers);
  print_floats("final_error_norm", &g.run.final_error_norm, 1);
  print_floats("q", g.run.q.data(), 6);
  std::printf("double_goal_instant %ld\n", d.run.goal_instant);
  std::printf("double_pull_ups %d\n", d.pull_ups);
  std::printf("double_first_pull_up %ld\n", d.first_pull_up);
  std::printf("double_resumed %ld\n", d.resumed);
  print_floats("double_max_abs_beta", d.max_abs_beta, ntrailer::firmware::kTrailers);
  print_floats("double_q", d.run.q.data(), 6);
  return file_ok && g.run.valid && library_match ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 1) return plain();
  if (argc == 2 && std::strcmp(argv[1], "joint-limits") == 0) return joint_limits();
  std::fprintf(stderr, "usage: e2a_host_reference [joint-limits]\n");
  return 2;
}
