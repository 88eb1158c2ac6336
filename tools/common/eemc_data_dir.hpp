#pragma once
// Where the project's own programs (the CLI, the examples, the benches and the tests) find the
// Bandai-Namco data: $EEMC_DATA when set and not empty, else the build's default, the CMake cache
// variable EEMC_DATA_DIR (../shared/data/bandai beside the source tree unless configured otherwise).
// Not part of the library, which never looks for data on its own.
#include <cstdlib>
#include <string>

#ifndef EEMC_DEFAULT_DATA_DIR
#error "EEMC_DEFAULT_DATA_DIR is set by CMake (target eemc_data_dir)"
#endif

namespace eemc::tools {

inline std::string sharedDataDirectory() {
  if (const char* env = std::getenv("EEMC_DATA"); env && *env) return env;
  return EEMC_DEFAULT_DATA_DIR;
}

// The neutral walk the examples and the benches default to.
inline std::string defaultNeutralWalk() { return sharedDataDirectory() + "/dataset-1/data/dataset-1_walk_normal_001.bvh"; }

}  // namespace eemc::tools
