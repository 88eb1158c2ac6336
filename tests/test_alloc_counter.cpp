// Global operator new replacement that counts allocations per thread (see alloc_counter.hpp).
// Only the unaligned forms are replaced; libstdc++ routes new[] and the nothrow forms through them.
#include <cstdlib>
#include <new>
#include <vector>

#include <catch2/catch.hpp>

#include "alloc_counter.hpp"

namespace {
thread_local std::uint64_t tAllocations = 0;
}

std::uint64_t eemc_test::allocationCount() { return tAllocations; }

void* operator new(std::size_t size) {
  ++tAllocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

TEST_CASE("allocation counter sees heap allocations", "[alloc]") {
  const auto before = eemc_test::allocationCount();
  auto* v = new std::vector<int>(100);
  delete v;
  CHECK(eemc_test::allocationCount() - before == 2);  // the vector object and its buffer
}
