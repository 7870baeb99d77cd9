// Firmware for QEMU's mps2-an386 (Cortex-M4F): the closed-loop E2A parking in float with N = 3
// fixed (e2a_parking.hpp), its final state printed over semihosting. Exit status 0 when the run
// was valid, matched the library's own loop bit for bit and never touched the heap.
//
// Instruction counting: the marker functions below bracket every control step, its trig floor
// and each period's RK4 substeps; firmware/insn_count_plugin.c counts the instructions QEMU
// executes between a *_begin marker and ntrailer_mark_end (ntrailer_mark_end_idle for a step
// that found the goal reached and computed no command).
#include "e2a_parking.hpp"

#include <reent.h>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>

extern "C" {
// Distinct bodies, so that no pass folds the markers into one function.
volatile int ntrailer_marker;
// Where the hooks' keep() puts each bracketed result: an object of static storage, so that the
// store stays even when run_e2a is inlined into main (a volatile member of a local MarkerHooks
// did not: GCC then dropped the stores, and the floor they kept alive with them).
volatile float ntrailer_sink;
__attribute__((noinline, used)) void ntrailer_mark_step_begin() {
  ntrailer_marker = 1;
}
__attribute__((noinline, used)) void ntrailer_mark_floor_begin() {
  ntrailer_marker = 2;
}
__attribute__((noinline, used)) void ntrailer_mark_plant_begin() {
  ntrailer_marker = 3;
}
__attribute__((noinline, used)) void ntrailer_mark_empty_begin() {
  ntrailer_marker = 4;
}
__attribute__((noinline, used)) void ntrailer_mark_end() {
  ntrailer_marker = 0;
}
__attribute__((noinline, used)) void ntrailer_mark_end_idle() {
  ntrailer_marker = -1;
}

// Heap accounting: linked with -Wl,--wrap=_sbrk,--wrap=_malloc_r,--wrap=_calloc_r,
// --wrap=_realloc_r. newlib-nano's stdio allocates its FILE structures once; the core must not
// allocate at all, which main() checks by counting the allocations made during the run.
int ntrailer_allocations;
void* __real__malloc_r(struct _reent*, size_t);
void* __real__calloc_r(struct _reent*, size_t, size_t);
void* __real__realloc_r(struct _reent*, void*, size_t);
void* __wrap__malloc_r(struct _reent* r, size_t n) {
  ++ntrailer_allocations;
  return __real__malloc_r(r, n);
}
void* __wrap__calloc_r(struct _reent* r, size_t n, size_t size) {
  ++ntrailer_allocations;
  return __real__calloc_r(r, n, size);
}
void* __wrap__realloc_r(struct _reent* r, void* p, size_t n) {
  ++ntrailer_allocations;
  return __real__realloc_r(r, p, n);
}
// A fixed arena for stdio's few bytes instead of an open-ended heap.
alignas(8) static unsigned char heap_arena[4096];
static std::size_t heap_used;
void* __wrap__sbrk(std::ptrdiff_t increment) {
  if (increment < 0 || heap_used + std::size_t(increment) > sizeof heap_arena)
    return reinterpret_cast<void*>(-1);
  void* p = heap_arena + heap_used;
  heap_used += std::size_t(increment);
  return p;
}
}

namespace {

// The markers, each with a compiler barrier on its inner side: the bracketed work cannot be
// scheduled across it, and keep() makes each result exist before the end marker.
struct MarkerHooks {
  static void barrier() noexcept { __asm__ volatile("" ::: "memory"); }
  void step_begin() noexcept {
    ntrailer_mark_step_begin();
    barrier();
  }
  void floor_begin() noexcept {
    ntrailer_mark_floor_begin();
    barrier();
  }
  void plant_begin() noexcept {
    ntrailer_mark_plant_begin();
    barrier();
  }
  void keep(float f) noexcept { ntrailer_sink = f; }
  void end() noexcept {
    barrier();
    ntrailer_mark_end();
  }
  void end_idle() noexcept {
    barrier();
    ntrailer_mark_end_idle();
  }
  // The bracketed work's inputs: the compiler must assume the barrier read and changed them, so
  // that nothing computed from them is hoisted above the begin marker.
  void opaque(const void* p) noexcept { __asm__ volatile("" : : "r"(p) : "memory"); }
};

// Floats as their bits (exact, for the comparison with the host) and in micro-units (to read):
// printf's %f would need the heap in newlib-nano.
void print_floats(const char* name, const float* v, int count) {
  std::printf("%s_bits", name);
  for (int i = 0; i < count; ++i) {
    unsigned long bits = 0;
    std::memcpy(&bits, &v[i], sizeof(float));
    std::printf(" %08lx", bits);
  }
  std::printf("\n%s_micro", name);
  for (int i = 0; i < count; ++i) std::printf(" %ld", std::lround(double(v[i]) * 1e6));
  std::printf("\n");
}

}  // namespace

int main() {
  // Unbuffered: stdio then needs no heap for a buffer.
  std::setvbuf(stdout, nullptr, _IONBF, 0);
  std::printf("ntrailer-firmware e2a N=3 float\n");
  // The markers' own cost, subtracted by the plugin's report: an empty bracket.
  for (int i = 0; i < 16; ++i) {
    ntrailer_mark_empty_begin();
    ntrailer_mark_end();
  }
  MarkerHooks hooks;
  const int allocations_before = ntrailer_allocations;
  const ntrailer::firmware::E2aResult<float> r = ntrailer::firmware::run_e2a<float>(hooks);
  const ntrailer::StateVector<float, ntrailer::firmware::kTrailers> q_lib =
      ntrailer::firmware::run_e2a_library<float>();
  const int run_allocations = ntrailer_allocations - allocations_before;
  const bool library_match = std::memcmp(q_lib.data(), r.q.data(), sizeof(float) * 6) == 0;

  std::printf("valid %d\n", int(r.valid));
  std::printf("instants %ld\n", r.instants);
  std::printf("goal_instant %ld\n", r.goal_instant);
  std::printf("not_ok %ld\n", r.not_ok);
  std::printf("library_match %d\n", int(library_match));
  std::printf("run_allocations %d\n", run_allocations);
  print_floats("final_error_norm", &r.final_error_norm, 1);
  print_floats("q", r.q.data(), 6);
  return r.valid && library_match && r.not_ok == 0 && run_allocations == 0 ? 0 : 1;
}
