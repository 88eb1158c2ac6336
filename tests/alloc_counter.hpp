#pragma once
// Heap-allocation counter for "no allocation per call" tests. tests/test_alloc_counter.cpp replaces
// the global operator new (once for the whole eemc-tests binary) and counts calls per thread.
// Usage: const auto before = eemc_test::allocationCount(); ...; CHECK(eemc_test::allocationCount() == before);
#include <cstdint>

namespace eemc_test {
std::uint64_t allocationCount();
}  // namespace eemc_test
