#pragma once
// Force-included into every eemc-tests translation unit (before any Eigen header): Eigen's own
// heap allocations become detectable. With EIGEN_RUNTIME_NO_MALLOC, Eigen checks a flag before
// each malloc; this eigen_assert turns a violation (or any other Eigen assertion) into an
// exception a test can see, in Release builds too.
#include <stdexcept>

#define EIGEN_RUNTIME_NO_MALLOC
namespace eemc_test {
struct EigenAssertion : std::logic_error {
  using std::logic_error::logic_error;
};
}  // namespace eemc_test
#define eigen_assert(x)                                                         \
  do {                                                                          \
    if (!(x)) throw ::eemc_test::EigenAssertion("Eigen assertion failed: " #x); \
  } while (false)
