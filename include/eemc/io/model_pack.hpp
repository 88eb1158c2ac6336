// The binary model pack (format "eemc-pack", docs/model-format.md): a whole ModelBundle in one file,
// in the evaluators' own layouts, so loading is a read, a checksum and a validation pass, with no text
// parsing and a few hundred allocations (the JSON bundle takes hundreds of thousands). `eemc pack`
// writes one from a JSON bundle. Reading checks everything the evaluators rely on (every child index
// inside its tree, every feature index inside the row, tree depths, layer shapes, finite values, the
// feature set and label table of this library), and a damaged or truncated file is refused by name and
// byte offset.
//
// This header only declares: it needs no JSON parser, no <filesystem> and no <fstream>. The reader's
// body is compiled once, in one source file of the program:
//
//   #define EEMC_MODEL_PACK_IMPLEMENTATION
//   #include <eemc/io/model_pack.hpp>
//
// or, header-only, in every file that includes this header: define EEMC_MODEL_PACK_HEADER_ONLY (the
// CMake target eemc::eemc does). The two ways may be mixed in one program: the header-only functions
// live in an inline namespace of their own, so they never collide with the compiled-once ones.
// (Include guard, not #pragma once: a file that defines EEMC_MODEL_PACK_IMPLEMENTATION after some
// other header already brought this one in still gets the body from the block at the end.)
#ifndef EEMC_IO_MODEL_PACK_HPP
#define EEMC_IO_MODEL_PACK_HPP

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include <eemc/core/result.hpp>
#include <eemc/io/impl/model_file_limit.hpp>
#include <eemc/io/impl/model_pack_format.hpp>
#include <eemc/models/model_bundle.hpp>

namespace eemc {

namespace detail {
// A std::filesystem::path, or any path type whose u8string() is a std::u8string.
template <class Path>
concept Utf8PathLike = std::same_as<decltype(std::declval<const Path&>().u8string()), std::u8string>;
}  // namespace detail

#ifdef EEMC_MODEL_PACK_HEADER_ONLY
inline namespace header_only_pack {
#endif

// The pack's bytes (`eemc pack` writes them to a file). A forest keeps no feature names in a pack (they
// were checked against the feature set when the bundle was loaded; the pack stores the feature set once).
Result<std::string> writeModelPack(const ModelBundle& bundle);

// `sourceName` opens every error message (usually the file name).
Result<ModelBundle> readModelPack(std::span<const std::byte> bytes, std::string_view sourceName = "<pack>");

// `path` is UTF-8 (on Windows it is converted to the system's wide names). A file larger than
// `maxBytes` (or not a regular file) is refused from its size, and one whose header does not match its
// size from the header, before the rest is read.
Result<ModelBundle> loadModelPack(std::string_view path, std::uintmax_t maxBytes = kMaxModelFileBytes);
// Whether the file starts with the pack's magic (false when it cannot be read).
bool isModelPackFile(std::string_view path);

// A std::filesystem::path works too, without this header naming <filesystem>.
template <detail::Utf8PathLike Path>
Result<ModelBundle> loadModelPack(const Path& path, std::uintmax_t maxBytes = kMaxModelFileBytes) {
  const std::u8string utf8 = path.u8string();
  return loadModelPack(std::string_view(reinterpret_cast<const char*>(utf8.data()), utf8.size()), maxBytes);
}
template <detail::Utf8PathLike Path>
bool isModelPackFile(const Path& path) {
  const std::u8string utf8 = path.u8string();
  return isModelPackFile(std::string_view(reinterpret_cast<const char*>(utf8.data()), utf8.size()));
}

#ifdef EEMC_MODEL_PACK_HEADER_ONLY
}  // namespace header_only_pack
#endif

}  // namespace eemc

#endif  // EEMC_IO_MODEL_PACK_HPP

#if defined(EEMC_MODEL_PACK_HEADER_ONLY) && defined(EEMC_MODEL_PACK_IMPLEMENTATION)
#error "EEMC_MODEL_PACK_HEADER_ONLY and EEMC_MODEL_PACK_IMPLEMENTATION are both defined: a header-only build needs no implementation file"
#endif

#if defined(EEMC_MODEL_PACK_IMPLEMENTATION) || defined(EEMC_MODEL_PACK_HEADER_ONLY)
#include <eemc/io/impl/model_pack_impl.hpp>
#endif
