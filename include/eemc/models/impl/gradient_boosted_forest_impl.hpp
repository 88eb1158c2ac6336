#pragma once
// Evaluator bodies of GradientBoostedForest (included by gradient_boosted_forest.hpp).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include <eemc/models/gradient_boosted_forest.hpp>

namespace eemc {

namespace detail {

// Objectives whose prediction is the raw margin (identity link). Anything else would need a link
// function (sigmoid, exp, softmax) that this evaluator deliberately does not apply.
inline bool isIdentityLinkObjective(std::string_view name) {
  return name == "reg:squarederror" || name == "reg:linear" || name == "reg:absoluteerror" || name == "reg:pseudohubererror";
}

}  // namespace detail

inline float GradientBoostedForest::predict(std::span<const float> row) const noexcept {
  bool finite = true;
  for (std::size_t f = 0; f < featureCount_; ++f) finite &= std::abs(row[f]) <= std::numeric_limits<float>::max();
  return finite ? predictRow<true>(row.data()) : predictRow<false>(row.data());
}

template <bool Finite>
inline float GradientBoostedForest::predictRow(const float* x) const noexcept {
  constexpr int K = 16;  // trees walked in lock step: 16 independent load chains
  const Node* nodes = nodes_.data();
  const float* leaves = leafValues_.data();
  const Tree* trees = trees_.data();
  const std::size_t n = trees_.size();
  float sum = baseScore_;
  std::size_t t = 0;
  for (; t + K <= n; t += K) {
    std::uint32_t idx[K];
    std::uint32_t depth = 0;
    for (int k = 0; k < K; ++k) {
      idx[k] = trees[t + static_cast<std::size_t>(k)].root;
      depth = std::max(depth, trees[t + static_cast<std::size_t>(k)].depth);
    }
    walkOneRow<K, Finite>(nodes, idx, x, depth);
    // Leaves are added in tree order: the same float roundings as XGBoost.
    for (int k = 0; k < K; ++k) sum += leaves[idx[k]];
  }
  for (; t < n; ++t) sum += leaves[leafOf<Finite>(trees[t], x)];
  return sum;
}

inline Status GradientBoostedForest::predictBatch(std::span<const float> rows, std::span<float> out) const {
  if (rows.size() != out.size() * featureCount_) {
    return makeError(ErrorCode::kInvalidArgument, "predictBatch: " + std::to_string(rows.size()) + " values for " + std::to_string(out.size()) +
                                                      " rows of " + std::to_string(featureCount_) + " features");
  }
  constexpr std::size_t kBlock = 64;  // rows per block: their features stay in L1 while the trees stream by
  constexpr int K = 8;                // rows of a block walked through one tree in lock step
  const Node* nodes = nodes_.data();
  const float* leaves = leafValues_.data();
  const std::size_t n = out.size();
  const std::size_t F = featureCount_;
  for (std::size_t start = 0; start < n; start += kBlock) {
    const std::size_t m = std::min(kBlock, n - start);
    float* y = out.data() + start;
    const float* x = rows.data() + start * F;
    for (std::size_t i = 0; i < m; ++i) y[i] = baseScore_;
    for (const Tree& tree : trees_) {
      std::size_t i = 0;
      for (; i + K <= m; i += K) {
        std::uint32_t idx[K];
        const float* r[K];
        for (int k = 0; k < K; ++k) {
          idx[k] = tree.root;
          r[k] = x + (i + static_cast<std::size_t>(k)) * F;
        }
        walk<K, false>(nodes, idx, r, tree.depth);
        for (int k = 0; k < K; ++k) y[i + static_cast<std::size_t>(k)] += leaves[idx[k]];
      }
      for (; i < m; ++i) y[i] += leaves[leafOf<false>(tree, x + i * F)];
    }
  }
  return Status::success();
}

}  // namespace eemc
