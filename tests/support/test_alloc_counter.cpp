// malloc interposition that counts allocations per thread (see alloc_counter.hpp). A definition of
// malloc in the executable takes precedence over glibc's for every caller, libstdc++ included;
// it forwards to glibc's own entry point, so free() stays the matching deallocator.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "support/alloc_counter.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define EEMC_TEST_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define EEMC_TEST_COUNT_MALLOC 0
#endif
#endif
#if !defined(EEMC_TEST_COUNT_MALLOC) && defined(__GLIBC__)
#define EEMC_TEST_COUNT_MALLOC 1
#endif
#ifndef EEMC_TEST_COUNT_MALLOC
#define EEMC_TEST_COUNT_MALLOC 0
#endif

namespace {
thread_local std::uint64_t tAllocations = 0;
}

#if EEMC_TEST_COUNT_MALLOC
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* malloc(std::size_t n) {
  ++tAllocations;
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t size) {
  ++tAllocations;
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t n) {
  ++tAllocations;
  return __libc_realloc(p, n);
}
#endif

bool eemc_test::allocationCountingAvailable() { return EEMC_TEST_COUNT_MALLOC != 0; }
std::uint64_t eemc_test::allocationCount() { return tAllocations; }

TEST_CASE("allocation counter sees heap allocations", "[alloc]") {
  if (!eemc_test::allocationCountingAvailable()) {
    WARN("allocation counting is unavailable in sanitizer builds");
    return;
  }
  const auto before = eemc_test::allocationCount();
  auto* v = new std::vector<int>(100);
  delete v;
  CHECK(eemc_test::allocationCount() - before >= 2);  // the vector object and its buffer
}
