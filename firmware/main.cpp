// Firmware for QEMU's mps2-an386 (Cortex-M4F): the closed-loop E2A parking in float with N = 3
// fixed (e2a_parking.hpp), its final state printed over semihosting. Exit status 0 when the run
// was valid, matched the library's own loop bit for bit and never touched the heap.
//
// Instruction counting: the marker functions (support.hpp) bracket every control step, its trig
// floor and each period's RK4 substeps; firmware/insn_count_plugin.c counts the instructions QEMU
// executes between a *_begin marker and ntrailer_mark_end (ntrailer_mark_end_idle for a step
// that found the goal reached and computed no command).
#include "e2a_parking.hpp"
#include "support.hpp"

#include <cstdio>
#include <cstring>

int main() {
  using namespace ntrailer::firmware;
  start("ntrailer-firmware e2a N=3 float");
  MarkerHooks hooks;
  const int allocations_before = ntrailer_allocations;
  const E2aResult<float> r = run_e2a<float>(hooks);
  const ntrailer::StateVector<float, kTrailers> q_lib = run_e2a_library<float>();
  const int run_allocations = ntrailer_allocations - allocations_before;
  const bool library_match = std::memcmp(q_lib.data(), r.q.data(), sizeof(float) * 6) == 0;

  std::printf("valid %d\n", int(r.valid));
  std::printf("instants %ld\n", r.instants);
  std::printf("goal_instant %ld\n", r.goal_instant);
  std::printf("not_ok %ld\n", r.not_ok);
  std::printf("library_match %d\n", int(library_match));
  std::printf("run_allocations %d\n", run_allocations);
  std::printf("stack_used %ld\n", stack_used());
  print_floats("final_error_norm", &r.final_error_norm, 1);
  print_floats("q", r.q.data(), 6);
  return r.valid && library_match && r.not_ok == 0 && run_allocations == 0 ? 0 : 1;
}
