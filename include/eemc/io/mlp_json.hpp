#pragma once
// Reading an Mlp from our JSON format "eemc-mlp" (docs/model-format.md); errors name the file and the
// JSON path of every problem.
#include <filesystem>
#include <string_view>

#include <eemc/core/result.hpp>
#include <eemc/models/mlp.hpp>

namespace eemc {

// sourceName prefixes every error message (usually the file name).
Result<Mlp> parseMlp(std::string_view jsonText, std::string_view sourceName = "<json>");
Result<Mlp> loadMlp(const std::filesystem::path& path);

}  // namespace eemc

#include <eemc/io/impl/mlp_json_impl.hpp>
