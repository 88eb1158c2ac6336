#pragma once
// The test binary's one heap-allocation counter, for "no allocation per call" tests:
// tests/support/test_alloc_counter.cpp interposes malloc, calloc and realloc (every operator new ends in
// malloc). Counting is per thread, so other threads' work cannot blur a count. Under ASan/TSan the sanitizer owns malloc, so counting is unavailable
// there. Usage: if (eemc_test::allocationCountingAvailable()) CHECK(allocationCount() == before);
#include <cstdint>

namespace eemc_test {
bool allocationCountingAvailable();
std::uint64_t allocationCount();
}  // namespace eemc_test
