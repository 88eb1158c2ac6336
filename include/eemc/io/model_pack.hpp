#pragma once
// The binary model pack (format "eemc-pack", docs/model-format.md): a whole ModelBundle in one file,
// in the evaluators' own layouts, so loading is a read, a checksum and a validation pass, with no text
// parsing and a few hundred allocations (the JSON bundle takes hundreds of thousands). `eemc pack`
// writes one from a JSON bundle. Reading checks everything the evaluators rely on (every child index
// inside its tree, every feature index inside the row, tree depths, layer shapes, finite values, the
// feature set and label table of this library), and a damaged or truncated file is refused by name and
// byte offset. This header needs no JSON parser.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include <eemc/core/result.hpp>
#include <eemc/io/impl/file_reader.hpp>
#include <eemc/models/model_bundle.hpp>

namespace eemc {

inline constexpr std::string_view kModelPackMagic = "EEMCPACK";  // the first 8 bytes of a pack
inline constexpr int kModelPackVersion = 3;                      // 2: each forest records its role; 3: the neutral pace

// The pack's bytes (`eemc pack` writes them to a file). A forest keeps no feature names in a pack (they
// were checked against the feature set when the bundle was loaded; the pack stores the feature set once).
Result<std::string> writeModelPack(const ModelBundle& bundle);

// `sourceName` opens every error message (usually the file name).
Result<ModelBundle> readModelPack(std::span<const std::byte> bytes, std::string_view sourceName = "<pack>");
// A file larger than `maxBytes` (or not a regular file) is refused from its size, and one whose header
// does not match its size from the header, before the rest is read.
Result<ModelBundle> loadModelPack(const std::filesystem::path& path, std::uintmax_t maxBytes = kMaxModelFileBytes);
// Whether the file starts with the pack's magic (false when it cannot be read).
bool isModelPackFile(const std::filesystem::path& path);

}  // namespace eemc

#include <eemc/io/impl/model_pack_impl.hpp>
