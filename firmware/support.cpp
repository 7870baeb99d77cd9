// The markers, the heap accounting and the printing every firmware image links (support.hpp).
#include "support.hpp"

#include <reent.h>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

extern "C" {
// Distinct bodies, so that no pass folds the markers into one function.
volatile int ntrailer_marker;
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
__attribute__((noinline, used)) void ntrailer_mark_plain_begin() {
  ntrailer_marker = 5;
}
__attribute__((noinline, used)) void ntrailer_mark_end() {
  ntrailer_marker = 0;
}
__attribute__((noinline, used)) void ntrailer_mark_end_idle() {
  ntrailer_marker = -1;
}
__attribute__((noinline, used)) void ntrailer_mark_as_limited() {
  ntrailer_marker = -2;
}
__attribute__((noinline, used)) void ntrailer_mark_as_pull_up() {
  ntrailer_marker = -3;
}
__attribute__((noinline, used)) void ntrailer_mark_as_idle() {
  ntrailer_marker = -4;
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

// The stack's ends (mps2-an386.ld): it grows down from _estack towards __heap_limit.
extern "C" std::uint32_t _estack[], __heap_limit[];

namespace ntrailer::firmware {

namespace {
constexpr std::uint32_t kStackPaint = 0xa5a5a5a5u;
}

void start(const char* banner) {
  // Paint the unused stack below this frame (keeping 256 bytes' distance from it), so that
  // stack_used() can find the deepest word any call wrote.
  auto* here = static_cast<std::uint32_t*>(__builtin_frame_address(0)) - 64;
  for (std::uint32_t* p = __heap_limit; p < here; ++p) *p = kStackPaint;
  std::setvbuf(stdout, nullptr, _IONBF, 0);
  std::printf("%s\n", banner);
  for (int i = 0; i < 16; ++i) {
    ntrailer_mark_empty_begin();
    ntrailer_mark_end();
  }
}

long stack_used() {
  const std::uint32_t* p = __heap_limit;
  while (p < _estack && *p == kStackPaint) ++p;
  return long(reinterpret_cast<const char*>(_estack) - reinterpret_cast<const char*>(p));
}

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

}  // namespace ntrailer::firmware
