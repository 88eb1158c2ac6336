#pragma once
// Reading and writing an ExpressionLayer as JSON (format "eemc-expression", version 1,
// docs/model-format.md); errors name the file and the JSON path of every problem.
#include <filesystem>
#include <string>
#include <string_view>

#include <eemc/core/result.hpp>
#include <eemc/models/expression_layer.hpp>

namespace eemc {

// sourceName prefixes every error message (usually the file name).
Result<ExpressionLayer> parseExpressionLayer(std::string_view jsonText, std::string_view sourceName = "<json>");
Result<ExpressionLayer> loadExpressionLayer(const std::filesystem::path& path);
// The file text; `provenance` is written as given (a JSON object's text, or empty).
std::string expressionLayerToJson(const ExpressionLayer& layer, std::string_view provenance = {});

}  // namespace eemc

#include <eemc/io/impl/expression_layer_json_impl.hpp>
