#pragma once
// The captured walk the benches run on when the shared dataset is present: $EEMC_DATA (when set and
// not empty), else ../shared/data/bandai beside the source tree, as the tests look for it.
#include <cstdlib>
#include <string>

namespace eemc_bench {

inline std::string capturedWalkPath() {
  const char* env = std::getenv("EEMC_DATA");
  const std::string dir = env && *env ? env : std::string(EEMC_SOURCE_DIR) + "/../shared/data/bandai";
  return dir + "/dataset-1/data/dataset-1_walk_normal_001.bvh";
}

}  // namespace eemc_bench
