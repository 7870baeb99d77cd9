// The second firmware image for QEMU's mps2-an386 (Cortex-M4F): the closed-loop E2A parking with
// joint limits |beta_i| <= 0.6 rad inside the joint guard and its pull-up recovery, in float with
// N = 3 fixed (e2a_joint_limits.hpp), its final state and the guard's record printed over
// semihosting. Exit status 0 when the run was valid, matched the library's own loop bit for bit,
// kept every joint within its limit and never touched the heap.
//
// Instruction counting as in main.cpp; the guarded steps are filed by class (support.hpp), and
// the plain cascade's step on the same inputs is bracketed as region `plain`.
#include "e2a_joint_limits.hpp"
#include "support.hpp"

#include <cstdio>
#include <cstring>

int main() {
  using namespace ntrailer::firmware;
  start("ntrailer-firmware e2a-joint-limits N=3 float");
  MarkerHooks hooks;
  const int allocations_before = ntrailer_allocations;
  const E2aGuardedResult<float> g = run_e2a_joint_limits<float>(hooks);
  const ntrailer::StateVector<float, kTrailers> q_lib = run_e2a_joint_limits_library<float>();
  const int run_allocations = ntrailer_allocations - allocations_before;
  const E2aResult<float>& r = g.run;
  const bool library_match = std::memcmp(q_lib.data(), r.q.data(), sizeof(float) * 6) == 0;
  bool within_limits = true;
  for (const float b : g.max_abs_beta)
    within_limits = within_limits && b <= E2aJointLimits<float>::joint_limit;

  std::printf("valid %d\n", int(r.valid));
  std::printf("instants %ld\n", r.instants);
  std::printf("goal_instant %ld\n", r.goal_instant);
  std::printf("not_ok %ld\n", r.not_ok);
  std::printf("library_match %d\n", int(library_match));
  std::printf("run_allocations %d\n", run_allocations);
  std::printf("stack_used %ld\n", stack_used());
  std::printf("pull_ups %d\n", g.pull_ups);
  std::printf("timeouts %d\n", g.timeouts);
  std::printf("first_pull_up %ld\n", g.first_pull_up);
  std::printf("resumed %ld\n", g.resumed);
  std::printf("mode_instants %ld %ld %ld %ld\n", g.mode_instants[0], g.mode_instants[1],
              g.mode_instants[2], g.mode_instants[3]);
  std::printf("limited_instants %ld\n", g.limited_instants);
  std::printf("within_limits %d\n", int(within_limits));
  print_floats("max_abs_beta", g.max_abs_beta, kTrailers);
  print_floats("final_error_norm", &r.final_error_norm, 1);
  print_floats("q", r.q.data(), 6);
  return r.valid && library_match && within_limits && r.not_ok == 0 && run_allocations == 0 ? 0 : 1;
}
