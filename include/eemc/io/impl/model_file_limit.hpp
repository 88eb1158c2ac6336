#pragma once
// The size limit of one model file, shared by the light pack header and the file readers.
#include <cstdint>

namespace eemc {

// A model file (or pack) larger than this is refused from its size, before a byte of it is read: the
// shipped files are at most 3 MB (ModelBundleLoadOptions::maxFileBytes, loadModelPack's maxBytes).
inline constexpr std::uintmax_t kMaxModelFileBytes = std::uintmax_t{64} << 20;

}  // namespace eemc
