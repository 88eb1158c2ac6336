#pragma once
// The classify/generate compositions of ModelBundle (included by model_bundle.hpp).
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

#include <eemc/models/model_bundle.hpp>

namespace eemc {

inline std::string ModelBundle::forestProblem(const GradientBoostedForest& f, std::string_view field) {
  const std::string want(field);
  if (f.role().empty()) return "the forest records no role (learner.attributes.eemc_role, which tools/train writes); it must be \"" + want + "\"";
  if (f.role() != want) return "the forest was made for " + f.role() + ", not " + want + " (files swapped, or one file named twice?)";
  if (const double bound = f.outputBound(); !(bound <= kMaxForestOutput)) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", bound);
    return std::string("its base score and largest leaves add up to ") + text +
           ", beyond the 1000 that a PAD axis, a latent coordinate or a standardised feature can mean";
  }
  return {};
}

inline Pad ModelBundle::classify(std::span<const float, kLmaFeatureCount> rawFeatures) const noexcept { return classify(rawFeatures, rawFeatures); }

inline Pad ModelBundle::classify(std::span<const float, kLmaFeatureCount> rawFeatures,
                                 std::span<const float, kLmaFeatureCount> contextMean) const noexcept {
  std::array<float, 2 * kLmaFeatureCount> z;
  standardiser_.standardise(rawFeatures, std::span<float>(z.data(), kLmaFeatureCount));
  std::span<const float> input(z.data(), kLmaFeatureCount);
  if (contextWindows_ > 0) {
    standardiser_.standardise(contextMean, std::span<float>(z.data() + kLmaFeatureCount, kLmaFeatureCount));
    input = std::span<const float>(z.data(), 2 * kLmaFeatureCount);
  }
  return Pad{classifier_[0].predict(input), classifier_[1].predict(input), classifier_[2].predict(input)};
}

inline ModelBundle::GeneratorWorkspace ModelBundle::makeGeneratorWorkspace() const {
  GeneratorWorkspace ws;
  ws.mlp = decoder_.makeWorkspace();
  ws.latent.resize(latent_.size());
  ws.standardised.resize(kLmaFeatureCount);
  return ws;
}

inline Status ModelBundle::generate(const Pad& target, std::span<float, kLmaFeatureCount> rawFeatures, GeneratorWorkspace& ws) const {
  if (!hasGenerator()) return makeError(ErrorCode::kUnsupported, "this model bundle has no generator");
  if (ws.latent.size() != latent_.size() || ws.standardised.size() != kLmaFeatureCount) {
    return makeError(ErrorCode::kInvalidArgument, "generate: workspace not made by this bundle (makeGeneratorWorkspace())");
  }
  const float pad[3] = {target.p, target.a, target.d};
  for (std::size_t k = 0; k < latent_.size(); ++k) ws.latent[k] = latent_[k].predict(pad);
  if (auto s = decoder_.predict(std::span<const double>(ws.latent), std::span<double>(ws.standardised), ws.mlp); !s) return s;
  standardiser_.destandardise(ws.standardised, rawFeatures);
  return checkGenerated(rawFeatures, "generate");
}

// The forests are bounded at load, but the decoder's layers are not: a generated feature that is not
// finite is an error, never a target. (Allocates only for the message.)
inline Status ModelBundle::checkGenerated(std::span<const float, kLmaFeatureCount> rawFeatures, const char* call) {
  for (std::size_t k = 0; k < kLmaFeatureCount; ++k) {
    if (std::isfinite(rawFeatures[k])) continue;
    // Appended piece by piece: GCC 12 warns (-Warray-bounds, a false positive) on the chain of '+'.
    std::string message(call);
    message += ": the models give feature ";
    message += kLmaFeatureNames[k];
    message += " a non-finite value (a damaged model file?)";
    return makeError(ErrorCode::kValidationError, message);
  }
  return Status::success();
}

inline Status ModelBundle::generateDirect(const Pad& target, std::span<float, kLmaFeatureCount> rawFeatures) const {
  if (!hasDirectForests()) return makeError(ErrorCode::kUnsupported, "this model bundle has no direct forests");
  const float pad[3] = {target.p, target.a, target.d};
  std::array<double, kLmaFeatureCount> z;
  for (std::size_t k = 0; k < kLmaFeatureCount; ++k) z[k] = direct_[k].predict(pad);
  standardiser_.destandardise(z, rawFeatures);
  return checkGenerated(rawFeatures, "generateDirect");
}

}  // namespace eemc
