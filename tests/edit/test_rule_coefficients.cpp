// The rules' coefficient fit: Powell against the closed form of each coefficient's 1-D quadratic, and
// its input checks.
#include <array>
#include <cmath>
#include <random>
#include <span>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/core/powell_minimizer.hpp>
#include <eemc/edit/rule_coefficients.hpp>

using namespace eemc;

namespace {
// The closed form of the coefficient fit's 1-D quadratic (rule_coefficients.hpp): Powell's oracle.
double ruleCoefficientClosedForm(RuleCoefficient k, std::span<const float> baseline, const LmaFeatureVector& target,
                                 const std::array<double, kLmaFeatureCount>& sigma) {
  const auto subset = kRuleFeatureSubsets[static_cast<int>(k)].view();
  double num = 0.0, den = 0.0;
  for (std::size_t row = 0; row + kLmaFeatureCount <= baseline.size(); row += kLmaFeatureCount)
    for (int j : subset) {
      const double w = 1.0 / (sigma[j] * sigma[j]);
      num += w * target[j] * baseline[row + j];
      den += w * double(baseline[row + j]) * baseline[row + j];
    }
  return den > 0.0 ? num / den : 1.0;
}
}  // namespace

TEST_CASE("Rule coefficients: Powell matches the 1-D closed form with 1/sigma^2 weights", "[powell][coefficients]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.2f, 2.0f);
  std::vector<float> baseline(40 * kLmaFeatureCount);
  for (auto& v : baseline) v = u(rng);
  LmaFeatureVector target{};
  std::array<double, kLmaFeatureCount> sigma{};
  for (std::size_t j = 0; j < kLmaFeatureCount; ++j) {
    target[j] = u(rng) * 1.3f;
    sigma[j] = 0.05 + 0.1 * j;
  }
  PowellMinimizer powell(1);
  auto fit = fitRuleCoefficients(baseline, target, sigma, powell);
  REQUIRE(fit.ok());
  for (std::size_t k = 0; k < kRuleCoefficientCount; ++k) {
    const double expected = ruleCoefficientClosedForm(static_cast<RuleCoefficient>(k), baseline, target, sigma);
    INFO(kRuleCoefficientNames[k]);
    CHECK(fit->coefficients[k] == Approx(expected).epsilon(1e-6));
    CHECK(fit->coefficients[k] != Approx(1.0).epsilon(1e-3));  // the data is not neutral: the fit moved
  }
  // Weighting matters: with equal sigmas the answer differs.
  std::array<double, kLmaFeatureCount> flat{};
  flat.fill(1.0);
  CHECK(ruleCoefficientClosedForm(RuleCoefficient::kHandsFromHips, baseline, target, flat) !=
        Approx(ruleCoefficientClosedForm(RuleCoefficient::kHandsFromHips, baseline, target, sigma)).epsilon(1e-4));
  // A target equal to the baseline mean scaled by 1.2 gives c = 1.2 for every coefficient.
  std::vector<float> one(baseline.begin(), baseline.begin() + kLmaFeatureCount);
  LmaFeatureVector scaled{};
  for (std::size_t j = 0; j < kLmaFeatureCount; ++j) scaled[j] = 1.2f * one[j];
  auto exact = fitRuleCoefficients(one, scaled, sigma, powell);
  REQUIRE(exact.ok());
  for (double c : exact->coefficients) CHECK(c == Approx(1.2).epsilon(1e-6));
}

TEST_CASE("Rule coefficients: bad input is rejected with the field named", "[powell][coefficients][errors]") {
  PowellMinimizer powell(1);
  std::vector<float> baseline(kLmaFeatureCount, 1.0f);
  LmaFeatureVector target{};
  target.fill(1.0f);
  std::array<double, kLmaFeatureCount> sigma{};
  sigma.fill(1.0);
  CHECK_THAT(fitRuleCoefficients({}, target, sigma, powell).error().message, Catch::Contains("whole 25-feature rows"));
  sigma[3] = 0.0;
  CHECK_THAT(fitRuleCoefficients(baseline, target, sigma, powell).error().message, Catch::Contains("max_stride_length"));
  sigma[3] = 1.0;
  target[0] = std::nanf("");
  CHECK_THAT(fitRuleCoefficients(baseline, target, sigma, powell).error().message, Catch::Contains("max_hand_distance"));
  target[0] = 1.0f;
  baseline[7] = INFINITY;
  CHECK_THAT(fitRuleCoefficients(baseline, target, sigma, powell).error().message, Catch::Contains("non-finite"));
  PowellMinimizer twoD(2);
  baseline[7] = 1.0f;
  CHECK_THAT(fitRuleCoefficients(baseline, target, sigma, twoD).error().message, Catch::Contains("1-D"));
}
