// Counts calls of the global operator new between start and stop (the malloc-guard idea of
// pinocchio's tests, for operator new); the replacement lives in allocation_counter.cpp.
#pragma once

namespace ntrailer::testing {
void start_counting_allocations() noexcept;
/// Stops counting and returns the number of allocations since start.
long stop_counting_allocations() noexcept;
}  // namespace ntrailer::testing
