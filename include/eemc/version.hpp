#pragma once
// EEMC's version, semantic versioning: the CMake project's VERSION (a test keeps the two equal).
#include <string_view>

#define EEMC_VERSION_MAJOR 0
#define EEMC_VERSION_MINOR 1
#define EEMC_VERSION_PATCH 0

namespace eemc {

inline constexpr int kVersionMajor = EEMC_VERSION_MAJOR;
inline constexpr int kVersionMinor = EEMC_VERSION_MINOR;
inline constexpr int kVersionPatch = EEMC_VERSION_PATCH;
inline constexpr std::string_view kVersionString = "0.1.0";

}  // namespace eemc
