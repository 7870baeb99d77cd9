#include "allocation_counter.hpp"

#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define NTRAILER_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define NTRAILER_COUNT_MALLOC 0
#endif
#endif
#ifndef NTRAILER_COUNT_MALLOC
#define NTRAILER_COUNT_MALLOC 1
#endif

namespace {
bool armed = false;
long count = 0;
void note() noexcept {
  if (armed) ++count;
}
}  // namespace

namespace ntrailer::test {
bool counts_malloc() noexcept {
  return NTRAILER_COUNT_MALLOC != 0;
}
void arm_allocation_counter() noexcept {
  count = 0;
  armed = true;
}
long disarm_allocation_counter() noexcept {
  armed = false;
  return count;
}
}  // namespace ntrailer::test

#if NTRAILER_COUNT_MALLOC
// glibc's own allocator under the names it exports for exactly this purpose.
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t size) {
  note();
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
#endif

void* operator new(std::size_t n) {
  note();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  note();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
