#pragma once
// FeatureStandardiser: z = (x - mean) / std per feature, the transform the models were trained behind.
// Computed in double and rounded to float, which is what numpy's (x - mean) / std followed by XGBoost's
// float32 input cast does, so standardised inputs match the training pipeline bit for bit.
// Guard: a std that is zero or at float-noise level relative to the mean (std <= 1e-6·|mean| + 1e-12)
// marks a constant feature; its scale becomes 1 (the feature is only centred) instead of amplifying noise.
// tools/train/eemc_export.py applies the same rule (guard_std).
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include <eemc/core/result.hpp>

namespace eemc {

class FeatureStandardiser {
 public:
  static constexpr double kRelativeTolerance = 1e-6;
  static constexpr double kAbsoluteTolerance = 1e-12;

  FeatureStandardiser() = default;

  // mean and std must have the same size; entries finite, std >= 0. Errors name the feature index.
  static Result<FeatureStandardiser> create(std::vector<double> mean, std::vector<double> stdev) {
    if (mean.size() != stdev.size() || mean.empty()) {
      return makeError(ErrorCode::kInvalidArgument,
                       "standardiser: mean has " + std::to_string(mean.size()) + " entries and std " + std::to_string(stdev.size()));
    }
    FeatureStandardiser s;
    for (std::size_t i = 0; i < mean.size(); ++i) {
      if (!std::isfinite(mean[i])) {
        return makeError(ErrorCode::kInvalidArgument, "standardiser: mean[" + std::to_string(i) + "] is not finite");
      }
      if (!std::isfinite(stdev[i]) || stdev[i] < 0.0) {
        return makeError(ErrorCode::kInvalidArgument, "standardiser: std[" + std::to_string(i) + "] must be finite and >= 0");
      }
      if (stdev[i] <= kRelativeTolerance * std::fabs(mean[i]) + kAbsoluteTolerance) {
        stdev[i] = 1.0;
        s.degenerate_.push_back(i);
      }
    }
    s.mean_ = std::move(mean);
    s.scale_ = std::move(stdev);
    return s;
  }

  std::size_t size() const noexcept { return mean_.size(); }
  const std::vector<double>& mean() const noexcept { return mean_; }
  // The std actually used (1 for degenerate features).
  const std::vector<double>& scale() const noexcept { return scale_; }
  const std::vector<std::size_t>& degenerateFeatures() const noexcept { return degenerate_; }

  // Preconditions: raw.size() == z.size() == size(). Never allocates.
  void standardise(std::span<const float> raw, std::span<float> z) const noexcept {
    for (std::size_t i = 0; i < mean_.size(); ++i) z[i] = static_cast<float>((double(raw[i]) - mean_[i]) / scale_[i]);
  }
  void destandardise(std::span<const double> z, std::span<double> raw) const noexcept {
    for (std::size_t i = 0; i < mean_.size(); ++i) raw[i] = z[i] * scale_[i] + mean_[i];
  }
  void destandardise(std::span<const double> z, std::span<float> raw) const noexcept {
    for (std::size_t i = 0; i < mean_.size(); ++i) raw[i] = static_cast<float>(z[i] * scale_[i] + mean_[i]);
  }

 private:
  friend struct ModelPackCodec;
  std::vector<double> mean_, scale_;
  std::vector<std::size_t> degenerate_;
};

}  // namespace eemc
