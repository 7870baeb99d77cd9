// Counts heap allocations while armed, for the comparators' no-allocation tests: every global
// operator new, and (outside the sanitizer builds, whose runtime owns malloc) every malloc,
// calloc and realloc, which Eigen's own allocations go through. allocation_counter.cpp defines
// the replacements; link it into the test binary once.
#pragma once

namespace ntrailer::test {

/// Whether malloc itself is counted in this build (not under AddressSanitizer).
bool counts_malloc() noexcept;
/// Starts counting from zero.
void arm_allocation_counter() noexcept;
/// Stops counting and returns the allocations since arm_allocation_counter().
long disarm_allocation_counter() noexcept;

}  // namespace ntrailer::test
