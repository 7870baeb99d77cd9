// What every firmware image shares: the marker functions the instruction-counting plugin
// (insn_count_plugin.c) brackets work with, the hooks that call them, the heap accounting, and
// printing floats over semihosting.
#pragma once

#include <cstdio>

extern "C" {
// Each *_begin opens a bracket of its region; ntrailer_mark_end closes it, ntrailer_mark_end_idle
// closes it as a step that found the goal reached. A ntrailer_mark_as_* call after a bracket's
// end (before the next begins) files that bracket under the class it names.
void ntrailer_mark_step_begin();
void ntrailer_mark_floor_begin();
void ntrailer_mark_plant_begin();
void ntrailer_mark_plain_begin();
void ntrailer_mark_empty_begin();
void ntrailer_mark_end();
void ntrailer_mark_end_idle();
void ntrailer_mark_as_limited();
void ntrailer_mark_as_pull_up();
void ntrailer_mark_as_idle();
/// Allocations made through newlib's malloc so far (wrapped, see support.cpp).
extern int ntrailer_allocations;
/// Where MarkerHooks::keep() puts each bracketed result: an object of static storage, so that
/// the store stays even when the loop is inlined into main (a volatile member of a local
/// MarkerHooks did not: GCC then dropped the stores, and the floor they kept alive with them).
extern volatile float ntrailer_sink;
}

namespace ntrailer::firmware {

/// The markers, each with a compiler barrier on its inner side: the bracketed work cannot be
/// scheduled across it, and keep() makes each result exist before the end marker.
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
  void plain_begin() noexcept {
    ntrailer_mark_plain_begin();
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
  // Outside any bracket: the class of the bracket just closed.
  void as_limited() noexcept { ntrailer_mark_as_limited(); }
  void as_pull_up() noexcept { ntrailer_mark_as_pull_up(); }
  void as_idle() noexcept { ntrailer_mark_as_idle(); }
  // The bracketed work's inputs: the compiler must assume the barrier read and changed them, so
  // that nothing computed from them is hoisted above the begin marker.
  void opaque(const void* p) noexcept { __asm__ volatile("" : : "r"(p) : "memory"); }
};

/// Unbuffered stdout (stdio then needs no heap for a buffer), the banner, the empty brackets
/// whose count (the markers' own cost) the test subtracts, and the stack painted for
/// stack_used().
void start(const char* banner);

/// The stack's high-water mark since start() [bytes]: the deepest word written, from the top of
/// RAM (start-up and main's own frames included).
long stack_used();

/// Floats as their bits (exact, for the comparison with the host) and in micro-units (to read):
/// printf's %f would need the heap in newlib-nano. Prints "NAME_bits ..." and "NAME_micro ...".
void print_floats(const char* name, const float* v, int count);

}  // namespace ntrailer::firmware
