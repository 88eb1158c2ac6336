#pragma once
// Bodies of io/model_pack.hpp's functions, which it includes in the one file that defines
// EEMC_MODEL_PACK_IMPLEMENTATION (ordinary functions) or in every file that defines
// EEMC_MODEL_PACK_HEADER_ONLY (inline ones, in their own inline namespace).
#include <filesystem>
#include <string>
#include <string_view>

#include <eemc/io/impl/model_pack_codec.hpp>

#ifdef EEMC_MODEL_PACK_HEADER_ONLY
#define EEMC_MODEL_PACK_FUNCTION inline
#else
#define EEMC_MODEL_PACK_FUNCTION
#endif

namespace eemc {

#ifdef EEMC_MODEL_PACK_HEADER_ONLY
inline namespace header_only_pack {
#endif

EEMC_MODEL_PACK_FUNCTION Result<std::string> writeModelPack(const ModelBundle& bundle) {
  if (!bundle.hasGenerator() && !bundle.hasDirectForests() && bundle.classifier(0).treeCount() == 0)
    return makeError(ErrorCode::kInvalidArgument, "writeModelPack: the bundle is empty (not loaded)");
  return ModelPackCodec::write(bundle);
}

EEMC_MODEL_PACK_FUNCTION Result<ModelBundle> readModelPack(std::span<const std::byte> bytes, std::string_view sourceName) {
  return ModelPackCodec::read(bytes, sourceName);
}

EEMC_MODEL_PACK_FUNCTION Result<ModelBundle> loadModelPack(std::string_view path, std::uintmax_t maxBytes) {
  const std::string src(path);
  // The system would end the name at the NUL and open some other file.
  if (path.find('\0') != std::string_view::npos)
    return makeError(ErrorCode::kInvalidArgument, "loadModelPack: the path holds a NUL character: " + escapeControlCharacters(src));
  return detail::loadModelPackFile(std::filesystem::path(std::u8string(path.begin(), path.end())), maxBytes, src);
}

EEMC_MODEL_PACK_FUNCTION bool isModelPackFile(std::string_view path) {
  return path.find('\0') == std::string_view::npos && detail::startsWithPackMagic(std::filesystem::path(std::u8string(path.begin(), path.end())));
}

#ifdef EEMC_MODEL_PACK_HEADER_ONLY
}  // namespace header_only_pack
#endif

}  // namespace eemc

#undef EEMC_MODEL_PACK_FUNCTION
