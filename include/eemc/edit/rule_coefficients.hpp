#pragma once
// The seven rule coefficients (docs/method.md, Coefficient fit) and their fit against the recorded baseline features.
// Each coefficient scales its feature subset S: E(c) = sum_i sum_{j in S} ((r_j - c f_ij) / sigma_j)^2,
// minimised by Powell from c = 1. (The original summed raw squares, so large features dominated.)
#include <array>
#include <cmath>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>

#include <eemc/core/lma_feature_set.hpp>
#include <eemc/core/powell_minimizer.hpp>
#include <eemc/core/result.hpp>

namespace eemc {

enum class RuleCoefficient { kPelvisHeight, kNeckBase, kHandsFromHips, kHandsToChest, kElbows, kFeet, kNeckPitch };
inline constexpr std::size_t kRuleCoefficientCount = 7;
using RuleCoefficients = std::array<double, kRuleCoefficientCount>;

inline constexpr std::array<std::string_view, kRuleCoefficientCount> kRuleCoefficientNames = {
    "c1_pelvis_height", "c2_neck_base", "c3a_hands_hips", "c3b_hands_chest", "c4_elbows", "c5_feet", "c6_neck_pitch"};

struct FeatureSubset {
  std::array<int, 6> indices{};
  int size = 0;
  constexpr FeatureSubset(std::initializer_list<LmaFeature> features) {
    for (LmaFeature f : features) indices[static_cast<std::size_t>(size++)] = featureIndex(f);
  }
  std::span<const int> view() const { return {indices.data(), static_cast<std::size_t>(size)}; }
};

// The features each coefficient is fitted on, in RuleCoefficient order.
inline constexpr std::array<FeatureSubset, kRuleCoefficientCount> kRuleFeatureSubsets = {{
    {LmaFeature::kChestPelvisDistance, LmaFeature::kTotalBodyVolume, LmaFeature::kLowerBodyVolume, LmaFeature::kFeetHipArea},
    {LmaFeature::kChestPelvisDistance, LmaFeature::kTotalBodyVolume, LmaFeature::kUpperBodyVolume},
    {LmaFeature::kMaxHandDistance, LmaFeature::kLeftHandHipDistance, LmaFeature::kRightHandHipDistance, LmaFeature::kTotalBodyVolume,
     LmaFeature::kUpperBodyVolume, LmaFeature::kHandsNeckArea},
    {LmaFeature::kMaxHandDistance, LmaFeature::kLeftHandChestDistance, LmaFeature::kRightHandChestDistance, LmaFeature::kTotalBodyVolume,
     LmaFeature::kUpperBodyVolume, LmaFeature::kHandsNeckArea},
    {LmaFeature::kLeftElbowHipDistance, LmaFeature::kRightElbowHipDistance, LmaFeature::kTotalBodyVolume, LmaFeature::kUpperBodyVolume},
    {LmaFeature::kMaxStrideLength, LmaFeature::kTotalBodyVolume, LmaFeature::kLowerBodyVolume, LmaFeature::kFeetHipArea},
    {LmaFeature::kNeckChestDistance, LmaFeature::kTotalBodyVolume, LmaFeature::kUpperBodyVolume},
}};

inline constexpr RuleCoefficients kNeutralCoefficients = {1, 1, 1, 1, 1, 1, 1};

// Weighted squared error of one coefficient (the objective above). `baseline` is row-major, n x 25.
inline double ruleCoefficientError(double c, RuleCoefficient k, std::span<const float> baseline, const LmaFeatureVector& target,
                                   const std::array<double, kLmaFeatureCount>& sigma) {
  const auto subset = kRuleFeatureSubsets[static_cast<std::size_t>(k)].view();
  double e = 0.0;
  for (std::size_t row = 0; row + kLmaFeatureCount <= baseline.size(); row += kLmaFeatureCount)
    for (const int feature : subset) {
      const auto j = static_cast<std::size_t>(feature);
      const double d = (target[j] - c * baseline[row + j]) / sigma[j];
      e += d * d;
    }
  return e;
}

// One coefficient by 1-D Powell from c = 1 (inputs as fitRuleCoefficients checks them). Adds the
// objective's evaluations to *evaluations when given. Allocation-free.
inline double fitRuleCoefficient(RuleCoefficient k, std::span<const float> baseline, const LmaFeatureVector& target,
                                 const std::array<double, kLmaFeatureCount>& sigma, PowellMinimizer& minimizer, int* evaluations = nullptr) {
  double c = 1.0;
  auto objective = [&](std::span<const double> x) { return ruleCoefficientError(x[0], k, baseline, target, sigma); };
  const PowellResult r = minimizer.minimize(objective, std::span<double>(&c, 1));
  if (evaluations) *evaluations += r.evaluations;
  return c;
}

struct RuleCoefficientFit {
  RuleCoefficients coefficients = kNeutralCoefficients;
  int evaluations = 0;
};

// Fits all seven coefficients, each by 1-D Powell from c = 1. Fails on an empty baseline, a
// non-finite value or a non-positive sigma.
inline Result<RuleCoefficientFit> fitRuleCoefficients(std::span<const float> baseline, const LmaFeatureVector& target,
                                                      const std::array<double, kLmaFeatureCount>& sigma, PowellMinimizer& minimizer) {
  if (baseline.empty() || baseline.size() % kLmaFeatureCount != 0)
    return makeError(ErrorCode::kInvalidArgument,
                     "coefficient fit: baseline must hold whole 25-feature rows (got " + std::to_string(baseline.size()) + " values)");
  if (minimizer.dimension() != 1) return makeError(ErrorCode::kInvalidArgument, "coefficient fit: needs a 1-D minimiser");
  for (std::size_t j = 0; j < kLmaFeatureCount; ++j) {
    if (!(sigma[j] > 0.0) || !std::isfinite(sigma[j]))
      return makeError(ErrorCode::kInvalidArgument, "coefficient fit: sigma of feature " + std::string(kLmaFeatureNames[j]) + " must be positive");
    if (!std::isfinite(target[j]))
      return makeError(ErrorCode::kInvalidArgument, "coefficient fit: target feature " + std::string(kLmaFeatureNames[j]) + " is not finite");
  }
  for (float v : baseline)
    if (!std::isfinite(v)) return makeError(ErrorCode::kInvalidArgument, "coefficient fit: baseline features contain a non-finite value");
  RuleCoefficientFit fit;
  for (std::size_t k = 0; k < kRuleCoefficientCount; ++k)
    fit.coefficients[k] = fitRuleCoefficient(static_cast<RuleCoefficient>(k), baseline, target, sigma, minimizer, &fit.evaluations);
  return fit;
}

}  // namespace eemc
