#pragma once
// The captured walk the benches run on when the shared dataset is present, found as the tests and the
// CLI find it (tools/common/eemc_data_dir.hpp).
#include <string>

#include "eemc_data_dir.hpp"

namespace eemc_bench {

inline std::string capturedWalkPath() { return eemc::tools::defaultNeutralWalk(); }

}  // namespace eemc_bench
