#pragma once
// GradientBoostedForest: an XGBoost regression model turned at load time into one flat, immutable node
// array that is evaluated without allocation and gives XGBoost's own float32 predictions bit for bit:
//   * features are float; a split sends x left when x < threshold (float compare), NaN follows default_left;
//   * a leaf's value is split_conditions[leaf];
//   * prediction = base_score, then += each tree's leaf value in tree order, in float, exactly like
//     XGBoost's CPU predictor (PredictByAllTrees adds one tree at a time into a float output buffer).
// Loading: <eemc/io/gradient_boosted_forest_json.hpp> reads XGBoost's JSON dumps, <eemc/io/model_pack.hpp>
// the binary model pack; both reject anything the evaluator would misread (docs/model-format.md).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <eemc/core/result.hpp>

namespace eemc {

class GradientBoostedForest {
 public:
  // Limits of the compact node layout, checked at load: 12 bits name a feature, 19 bits a child's
  // offset within its tree (room for complete trees of depth 18).
  static constexpr std::size_t kMaxFeatures = 4096;
  static constexpr std::size_t kMaxTreeNodes = std::size_t{1} << 19;
  // No prediction may come near float's range (3.4e38): a forest whose base score and largest leaves
  // can add up to more (outputBound()) is refused at load, so predict() is always finite.
  static constexpr double kMaxOutputBound = 1e30;

  // An empty forest has no trees and no features; predict() returns 0.
  GradientBoostedForest() = default;

  std::size_t featureCount() const noexcept { return featureCount_; }
  std::size_t treeCount() const noexcept { return trees_.size(); }
  std::size_t nodeCount() const noexcept { return nodes_.size(); }
  std::size_t maxDepth() const noexcept { return maxDepth_; }
  float baseScore() const noexcept { return baseScore_; }
  const std::string& objective() const noexcept { return objective_; }
  // Names stored in the model (learner.feature_names); empty when the model was trained without them.
  const std::vector<std::string>& featureNames() const noexcept { return featureNames_; }
  // XGBoost version that wrote the file ([major, minor, patch]; zeros when absent).
  const std::vector<int>& writerVersion() const noexcept { return version_; }
  // The part the forest plays in a model bundle, as the trainer recorded it (learner.attributes.eemc_role
  // in XGBoost's JSON, e.g. "classifier.pleasure" or "generator.direct_forests[7]"); empty when none.
  const std::string& role() const noexcept { return role_; }
  // |base score| + the sum over trees of each tree's largest |leaf|: no prediction is larger in magnitude.
  double outputBound() const noexcept {
    double bound = std::fabs(static_cast<double>(baseScore_));
    for (std::size_t t = 0; t < trees_.size(); ++t) {
      const std::size_t end = t + 1 < trees_.size() ? trees_[t + 1].root : nodes_.size();
      double largest = 0.0;
      for (std::size_t i = trees_[t].root; i < end; ++i)
        if ((nodes_[i].word >> kOffsetShift) == 0) largest = std::max(largest, std::fabs(static_cast<double>(leafValues_[i])));
      bound += largest;
    }
    return bound;
  }

  // One row of featureCount() floats (NaN = missing). Precondition: row.size() >= featureCount().
  float predict(std::span<const float> row) const noexcept;

  // rows holds out.size() rows of featureCount() floats each, row-major. Returns kInvalidArgument on a size
  // mismatch. Evaluates blocks of rows tree by tree (cache-friendly), each row still summed in tree order.
  Status predictBatch(std::span<const float> rows, std::span<float> out) const;

 private:
  // 8 bytes, breadth-first within each tree, so a node's children are adjacent and a short way on:
  // left = this + offset, right = left + 1. A leaf has offset 0 and threshold +inf: every finite x goes
  // "left" by 0 and stays, so a walk takes a fixed number of steps (the tree's depth) with no "is this
  // a leaf?" test on the way. Leaf values live apart (leafValues_), read once per tree.
  struct Node {
    float threshold;
    std::uint32_t word;  // feature | kDefaultLeft | offset << kOffsetShift
  };
  struct Tree {
    std::uint32_t root;
    std::uint32_t depth;  // longest root-to-leaf path, in steps
  };
  static constexpr std::uint32_t kFeatureMask = 0xfffu;
  static constexpr std::uint32_t kDefaultLeft = 0x1000u;
  static constexpr int kOffsetShift = 13;

  // One step down, branch-free: with real data the direction is a coin flip the branch predictor loses.
  // `Finite`: the caller checked that the row has no NaN or infinity, so the default direction never
  // applies and a leaf's +inf keeps every value in place (the same path in fewer instructions; the
  // controller's features are always finite). Otherwise x < t is false for NaN, so a missing value goes
  // right unless the node defaults left, and a leaf (offset 0) is held explicitly.
  template <bool Finite>
  static std::uint32_t step(const Node& n, std::uint32_t idx, const float* row) noexcept {
    const std::uint32_t w = n.word;
    const float x = row[w & kFeatureMask];
    const std::uint32_t offset = w >> kOffsetShift;
    std::uint32_t right = static_cast<std::uint32_t>(!(x < n.threshold));
    if constexpr (!Finite) {
      const std::uint32_t nanLeft = static_cast<std::uint32_t>(x != x) & ((w & kDefaultLeft) >> 12);
      right &= ~nanLeft & static_cast<std::uint32_t>(offset != 0);
    }
    return idx + offset + right;
  }

  template <bool Finite>
  std::uint32_t leafOf(Tree tree, const float* row) const noexcept {
    const Node* nodes = nodes_.data();
    std::uint32_t idx = tree.root;
    for (std::uint32_t d = 0; d < tree.depth; ++d) idx = step<Finite>(nodes[idx], idx, row);
    return idx;
  }

  // K independent walks (K trees for one row, or one tree for K rows) in lock step for `depth` steps:
  // their load chains do not depend on each other, so the CPU overlaps them.
  template <std::size_t K, bool Finite>
  static void walk(const Node* nodes, std::uint32_t (&idx)[K], const float* const (&rows)[K], std::uint32_t depth) noexcept {
    for (std::uint32_t d = 0; d < depth; ++d) {
      for (std::size_t k = 0; k < K; ++k) idx[k] = step<Finite>(nodes[idx[k]], idx[k], rows[k]);
    }
  }
  template <std::size_t K, bool Finite>
  static void walkOneRow(const Node* nodes, std::uint32_t (&idx)[K], const float* row, std::uint32_t depth) noexcept {
    for (std::uint32_t d = 0; d < depth; ++d) {
      for (std::size_t k = 0; k < K; ++k) idx[k] = step<Finite>(nodes[idx[k]], idx[k], row);
    }
  }
  template <bool Finite>
  float predictRow(const float* x) const noexcept;

  friend struct ForestBuilder;
  friend struct ModelPackCodec;

  std::vector<Node> nodes_;
  std::vector<float> leafValues_;  // per node; meaningful at leaves
  std::vector<Tree> trees_;
  std::size_t featureCount_ = 0;
  std::size_t maxDepth_ = 0;
  float baseScore_ = 0.0f;
  std::string objective_;
  std::vector<std::string> featureNames_;
  std::vector<int> version_ = {0, 0, 0};
  std::string role_;
};

}  // namespace eemc

#include <eemc/models/impl/gradient_boosted_forest_impl.hpp>
