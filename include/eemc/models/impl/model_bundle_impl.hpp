#pragma once
// The classify/generate compositions of ModelBundle (included by model_bundle.hpp).
#include <array>

#include <eemc/models/model_bundle.hpp>

namespace eemc {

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
  return Status::success();
}

inline Status ModelBundle::generateDirect(const Pad& target, std::span<float, kLmaFeatureCount> rawFeatures) const {
  if (!hasDirectForests()) return makeError(ErrorCode::kUnsupported, "this model bundle has no direct forests");
  const float pad[3] = {target.p, target.a, target.d};
  std::array<double, kLmaFeatureCount> z;
  for (std::size_t k = 0; k < kLmaFeatureCount; ++k) z[k] = direct_[k].predict(pad);
  standardiser_.destandardise(z, rawFeatures);
  return Status::success();
}

}  // namespace eemc
