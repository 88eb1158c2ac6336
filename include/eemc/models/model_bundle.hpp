#pragma once
// ModelBundle: everything the controller needs, named by one manifest (models/eemc-models.json, format
// "eemc-models", docs/model-format.md): the feature standardiser, the three classifier forests (LMA
// features -> P, A, D), the generator (latent forests PAD -> latent code, decoder MLP latent ->
// standardised features, optionally direct forests PAD -> each standardised feature), the label table and
// provenance. Loading checks the feature set version and names, the label table and every model's shape,
// and reports all problems at once, each by file and field. Loading: <eemc/io/model_bundle_json.hpp>
// (the manifest and the JSON dumps it names, or a pack), <eemc/io/model_pack.hpp> (the binary pack,
// without a JSON parser). Code that only runs controllers includes neither.
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <eemc/core/lma_feature_set.hpp>
#include <eemc/core/pad.hpp>
#include <eemc/core/result.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/models/expression_layer.hpp>
#include <eemc/models/feature_standardiser.hpp>
#include <eemc/models/gradient_boosted_forest.hpp>
#include <eemc/models/mlp.hpp>

namespace eemc {

// Classifier inputs past the 25 features are named with this prefix + the feature name.
inline constexpr std::string_view kContextFeaturePrefix = "context_mean_";

struct BundleProvenance {
  std::string data;     // what the models were trained on
  std::string created;  // ISO date
  std::string notes;    // free text (optional)
  // provenance.metrics flattened to dotted names: {"classifier": {"mae": {"p": 0.03}}} -> "classifier.mae.p".
  std::vector<std::pair<std::string, double>> metrics;
};

class ModelBundle {
 public:
  static constexpr int kFormatVersion = 1;
  // Every output of a bundle's forests is a PAD axis, a latent coordinate or a standardised feature, a
  // few units each (the shipped forests reach at most 25): a forest that can predict beyond this is
  // refused at load.
  static constexpr double kMaxForestOutput = 1000.0;

  // What loading checks of each forest, from JSON or a pack: that it was made for `field` (the part the
  // manifest names it for, e.g. "classifier.arousal", "generator.direct_forests[3]"; the forest's role())
  // and that its predictions stay within kMaxForestOutput. The problem, or empty.
  static std::string forestProblem(const GradientBoostedForest& f, std::string_view field);

  // Scratch for generate(): the decoder's workspace plus the latent and output vectors.
  struct GeneratorWorkspace {
    Mlp::Workspace mlp;
    std::vector<double> latent, standardised;
  };

  const FeatureStandardiser& standardiser() const noexcept { return standardiser_; }
  // axis 0 = pleasure, 1 = arousal, 2 = dominance.
  const GradientBoostedForest& classifier(std::size_t axis) const noexcept { return classifier_[axis]; }
  bool hasGenerator() const noexcept { return !latent_.empty(); }
  std::span<const GradientBoostedForest> latentForests() const noexcept { return latent_; }
  const Mlp& decoder() const noexcept { return decoder_; }
  bool hasDirectForests() const noexcept { return !direct_.empty(); }
  std::span<const GradientBoostedForest> directForests() const noexcept { return direct_; }
  const BundleProvenance& provenance() const noexcept { return provenance_; }
  // The expression layer (manifest "expression", optional): what the actors' emotional walks change.
  bool hasExpressionLayer() const noexcept { return expression_.has_value(); }
  const ExpressionLayer& expressionLayer() const noexcept { return *expression_; }
  // Replaces (or, with nullopt, removes) the layer of this copy: a tool comparing layers copies the
  // bundle, sets its own and shares the copy.
  void setExpressionLayer(std::optional<ExpressionLayer> layer) { expression_ = std::move(layer); }
  // The manifest or pack it was loaded from, as the loader was given it (empty when from memory).
  const std::string& sourcePath() const noexcept { return source_; }

  // Keyframes whose mean the classifier also sees (manifest "classifier_context.windows"); 0 = none.
  int classifierContextWindows() const noexcept { return contextWindows_; }
  // PAD of one raw (unstandardised) feature vector: standardise, then the three forests. No allocation.
  // With a context classifier, `contextMean` is the mean raw features of the last
  // classifierContextWindows() keyframes (FeatureContext keeps it); the one-argument form treats
  // the vector as a steady motion, its own context.
  Pad classify(std::span<const float, kLmaFeatureCount> rawFeatures) const noexcept;
  Pad classify(std::span<const float, kLmaFeatureCount> rawFeatures, std::span<const float, kLmaFeatureCount> contextMean) const noexcept;

  GeneratorWorkspace makeGeneratorWorkspace() const;
  // Autoencoder mode: latent forests -> decoder -> de-standardise into raw features. No allocation.
  Status generate(const Pad& target, std::span<float, kLmaFeatureCount> rawFeatures, GeneratorWorkspace& ws) const;
  // Direct mode: one forest per feature. kUnsupported when the bundle has no direct forests.
  Status generateDirect(const Pad& target, std::span<float, kLmaFeatureCount> rawFeatures) const;

 private:
  static Status checkGenerated(std::span<const float, kLmaFeatureCount> rawFeatures, const char* call);

  friend struct BundleLoader;
  friend struct ModelPackCodec;
  FeatureStandardiser standardiser_;
  std::array<GradientBoostedForest, 3> classifier_;
  std::vector<GradientBoostedForest> latent_;
  Mlp decoder_;
  std::vector<GradientBoostedForest> direct_;
  std::optional<ExpressionLayer> expression_;
  BundleProvenance provenance_;
  std::string source_;
  int contextWindows_ = 0;
};

}  // namespace eemc

#include <eemc/models/impl/model_bundle_impl.hpp>
