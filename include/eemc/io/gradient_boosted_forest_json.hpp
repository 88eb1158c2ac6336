#pragma once
// Reading an XGBoost regression model (JSON from Booster.save_model("m.json"), XGBoost 1.7 and later)
// into a GradientBoostedForest. Everything the evaluator would misread is rejected, each problem named
// by file and JSON path (docs/model-format.md). Kept out of gradient_boosted_forest.hpp so code that only
// evaluates forests does not compile a JSON parser.
#include <filesystem>
#include <string_view>

#include <eemc/core/result.hpp>
#include <eemc/models/gradient_boosted_forest.hpp>

namespace eemc {

// sourceName prefixes every error message (usually the file name).
Result<GradientBoostedForest> parseGradientBoostedForest(std::string_view jsonText, std::string_view sourceName = "<json>");
Result<GradientBoostedForest> loadGradientBoostedForest(const std::filesystem::path& path);

}  // namespace eemc

#include <eemc/io/impl/gradient_boosted_forest_json_impl.hpp>
