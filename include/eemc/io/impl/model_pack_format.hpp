#pragma once
// The pack's magic and format version, shared by the light header and the codec.
#include <string_view>

namespace eemc {

inline constexpr std::string_view kModelPackMagic = "EEMCPACK";  // the first 8 bytes of a pack
inline constexpr int kModelPackVersion = 3;                      // 2: each forest records its role; 3: the neutral pace

}  // namespace eemc
