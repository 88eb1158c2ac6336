#pragma once
// Reading a ModelBundle from its manifest (format "eemc-models", docs/model-format.md) and the JSON
// model dumps it names: the feature standardiser, the classifier, generator and expression layer files.
// Every problem is reported, each by file and field. loadModelBundle() also takes a binary model pack
// (io/model_pack.hpp), recognised by its first bytes, so a tool's --models accepts either.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <string_view>

#include <eemc/core/result.hpp>
#include <eemc/io/model_pack.hpp>
#include <eemc/models/model_bundle.hpp>

namespace eemc {

// Reads one file of a bundle: the manifest, then each file it names, joined to the manifest's directory.
// An engine passes its own (a pak file, an asset system); the error it returns is reported under the
// manifest field that named the file.
using ModelFileReader = std::function<Result<std::string>(const std::filesystem::path& path)>;

struct ModelBundleLoadOptions {
  // The manifest's files must lie in its directory unless this is set (absolute paths, "..", and on
  // the file system symbolic links that lead out of it).
  bool allowPathsOutsideBundle = false;
  // Unset: the file system (and a pack is recognised).
  ModelFileReader reader;
  // Each file read from the file system, the manifest and a pack included, at most (kMaxModelFileBytes,
  // io/model_pack.hpp); a larger one is refused from its size, before a byte of it is read.
  std::uintmax_t maxFileBytes = kMaxModelFileBytes;
};

Result<ModelBundle> loadModelBundle(const std::filesystem::path& manifestOrPack, const ModelBundleLoadOptions& options = {});
// From bytes in memory: every file of the bundle by its path relative to the manifest (as the
// manifest names it, '/' separated), the manifest itself under `manifestName`. The bytes are parsed,
// not kept: the views need only live through the call. (A pack in memory: readModelPack.)
Result<ModelBundle> loadModelBundleFromMemory(const std::map<std::string, std::string_view, std::less<>>& files,
                                              std::string_view manifestName = "eemc-models.json");

}  // namespace eemc

#include <eemc/io/impl/model_bundle_json_impl.hpp>
