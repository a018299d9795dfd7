// Allocation counting for the tests that show a path does not allocate (the FRI cycle, the
// explorer's cycle, the store's and the recorder's taps, calibration evaluation). Linking
// tests/common/counting_new.cpp into a test executable replaces the global operator new/delete
// there with counting ones; these read the counters.
#pragma once

#include <cstdint>

namespace palpa::test {

// Allocations made by every thread since the program started.
std::uint64_t allocations() noexcept;
// Allocations made by the calling thread since it started.
std::uint64_t thread_allocations() noexcept;

}  // namespace palpa::test
