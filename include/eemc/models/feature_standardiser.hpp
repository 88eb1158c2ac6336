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
  // The features are a few body scales (per second, per second squared): a mean or a std beyond this
  // is a damaged file, and would make standardised values (and generated features) overflow.
  static constexpr double kMaxMagnitude = 1e6;

  // Whether a std of `sd` marks a constant feature of mean `mean` (its scale is then 1).
  static bool isDegenerate(double mean, double sd) { return sd <= kRelativeTolerance * std::fabs(mean) + kAbsoluteTolerance; }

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
      if (!(std::fabs(mean[i]) <= kMaxMagnitude) || !(stdev[i] <= kMaxMagnitude)) {
        return makeError(ErrorCode::kInvalidArgument, "standardiser: mean[" + std::to_string(i) + "] and std[" + std::to_string(i) +
                                                          "] must lie within 1e6 (a feature is a few body scales)");
      }
      if (isDegenerate(mean[i], stdev[i])) {
        stdev[i] = 1.0;
        s.degenerate_.push_back(i);
      }
    }
    s.mean_ = std::move(mean);
    s.scale_ = std::move(stdev);
    return s;
  }

  // The stored form (a pack keeps it): means, scales and the constant features, checked to be what
  // create() makes of some mean and std (a scale that create() would have guarded is refused, not used).
  static Result<FeatureStandardiser> fromScales(std::vector<double> mean, std::vector<double> scale, std::vector<std::size_t> degenerate) {
    if (mean.size() != scale.size() || mean.empty())
      return makeError(ErrorCode::kInvalidArgument,
                       "standardiser: mean has " + std::to_string(mean.size()) + " entries and scale " + std::to_string(scale.size()));
    std::size_t next = 0;  // degenerate features are listed once each, in order
    for (std::size_t i = 0; i < mean.size(); ++i) {
      std::string at(1, '[');  // appended: GCC 12 warns falsely (-Wstringop-overflow) on "[" + std::to_string(i)
      at += std::to_string(i);
      at += ']';
      if (!std::isfinite(mean[i]) || !(std::fabs(mean[i]) <= kMaxMagnitude))
        return makeError(ErrorCode::kInvalidArgument, "standardiser: mean" + at + " must be finite and within +-1e6");
      const bool constant = next < degenerate.size() && degenerate[next] == i;
      if (constant) {
        ++next;
        if (scale[i] != 1.0) return makeError(ErrorCode::kInvalidArgument, "standardiser: constant feature " + at + " must have scale 1");
      } else if (!std::isfinite(scale[i]) || !(scale[i] <= kMaxMagnitude) || isDegenerate(mean[i], scale[i])) {
        return makeError(ErrorCode::kInvalidArgument,
                         "standardiser: scale" + at + " must be finite, at most 1e6, and above the constant-feature guard (1e-6 |mean| + 1e-12)");
      }
    }
    if (next != degenerate.size())
      return makeError(ErrorCode::kInvalidArgument, "standardiser: the constant features must be listed once each, in order, within the features");
    FeatureStandardiser s;
    s.mean_ = std::move(mean);
    s.scale_ = std::move(scale);
    s.degenerate_ = std::move(degenerate);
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
