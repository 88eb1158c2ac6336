#pragma once
// Within a NoAllocationScope, operator new is counted (alloc_counter.hpp) and Eigen's heap
// allocations throw eemc_test::EigenAssertion (eigen_test_config.hpp). Use:
//   { eemc_test::NoAllocationScope scope; work(); CHECK(scope.allocations() == 0); }
#include <cstdint>

#include <Eigen/Core>

#include "alloc_counter.hpp"

namespace eemc_test {

class NoAllocationScope {
 public:
#ifdef EIGEN_RUNTIME_NO_MALLOC  // set by eigen_test_config.hpp, force-included by tests/CMakeLists.txt
  NoAllocationScope() : before_(allocationCount()) { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoAllocationScope() { Eigen::internal::set_is_malloc_allowed(true); }
#else
  NoAllocationScope() : before_(allocationCount()) {}
#endif
  NoAllocationScope(const NoAllocationScope&) = delete;
  NoAllocationScope& operator=(const NoAllocationScope&) = delete;
  std::uint64_t allocations() const { return allocationCount() - before_; }

 private:
  std::uint64_t before_;
};

}  // namespace eemc_test
