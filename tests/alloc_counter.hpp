#pragma once
// Heap-allocation counter for "no allocation per call" tests. tests/test_alloc_counter.cpp
// interposes malloc (not operator new, which test_model_noalloc.cpp replaces), so both
// mechanisms coexist in one eemc-tests binary; every operator new ends in malloc. Counting is
// per thread. Under ASan/TSan the sanitizer owns malloc, so counting is unavailable there.
// Usage: if (eemc_test::allocationCountingAvailable()) CHECK(allocationCount() == before);
#include <cstdint>

namespace eemc_test {
bool allocationCountingAvailable();
std::uint64_t allocationCount();
}  // namespace eemc_test
