#pragma once
// The mean raw features of the last N keyframes, kept while streaming, for a context classifier
// (ModelBundle::classifierContextWindows()). Fixed capacity after construction: add() never allocates.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <eemc/core/lma_feature_set.hpp>

namespace eemc {

class FeatureContext {
 public:
  explicit FeatureContext(int windows = 1) : windows_(static_cast<std::size_t>(std::max(1, windows))), ring_(windows_ * kLmaFeatureCount) {}

  void reset() { next_ = count_ = 0; }
  // Adds a keyframe's features; mean() then covers it and up to windows - 1 before it.
  void add(std::span<const float, kLmaFeatureCount> features) {
    std::copy(features.begin(), features.end(), ring_.begin() + static_cast<std::ptrdiff_t>(next_ * kLmaFeatureCount));
    next_ = (next_ + 1) % windows_;
    count_ = std::min(count_ + 1, windows_);
    for (std::size_t j = 0; j < kLmaFeatureCount; ++j) {
      double s = 0.0;  // summed afresh each time: no drift over hours of play
      for (std::size_t i = 0; i < count_; ++i) s += ring_[i * kLmaFeatureCount + j];
      mean_[j] = static_cast<float>(s / static_cast<double>(count_));
    }
  }
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.ring_);
    a.bounded(s.next_, 0, static_cast<std::int64_t>(s.windows_) - 1, "the feature context's ring position is out of range");
    a.bounded(s.count_, 0, static_cast<std::int64_t>(s.windows_), "the feature context's count is out of range");
    a(s.mean_);
  }
  const LmaFeatureVector& mean() const { return mean_; }
  std::size_t count() const { return count_; }
  std::size_t windows() const { return windows_; }

 private:
  std::size_t windows_;
  std::vector<float> ring_;
  std::size_t next_ = 0, count_ = 0;
  LmaFeatureVector mean_{};
};

}  // namespace eemc
