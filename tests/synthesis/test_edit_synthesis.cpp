// Synthesis spread over frames: one stage per step (the generator, each rule coefficient, the effort),
// nothing before enough baseline, and requests coalesced so the latest target always arrives.
#include <optional>

#include <catch2/catch.hpp>

#include <eemc/offline/lma_clip_features.hpp>
#include <eemc/offline/sample_motion.hpp>
#include <eemc/synthesis/edit_synthesis.hpp>

#include "support/shipped_models.hpp"

using namespace eemc;

namespace {
EditSynthesis withBaseline(int keyframes) {
  EditSynthesis s(test::shippedModels(), EditSynthesisSettings{});
  const auto features = extractClipFeatures(makeSampleWalk()).value();
  REQUIRE(features.size() >= static_cast<std::size_t>(keyframes));
  for (int k = 0; k < keyframes; ++k) s.recordBaseline(features[static_cast<std::size_t>(k)].features, EffortWindow{});
  return s;
}
int stepsUntilReady(EditSynthesis& s, std::optional<SynthesizedEdit>& done) {
  int steps = 0;
  while (!(done = s.step()) && steps < 100) ++steps;
  return steps + 1;
}
}  // namespace

TEST_CASE("Edit synthesis: waits for its baseline, then one stage per step", "[synthesis]") {
  EditSynthesis s = withBaseline(3);  // fewer than minBaselineKeyframes (6)
  const Pad sad{-0.6f, -0.4f, -0.3f};
  CHECK(s.request(sad, std::nullopt));
  for (int k = 0; k < 5; ++k) CHECK_FALSE(s.step().has_value());
  CHECK(s.status() == SynthesisStatus::kInProgress);

  EditSynthesis ready = withBaseline(12);
  REQUIRE(ready.request(sad, std::nullopt));
  std::optional<SynthesizedEdit> done;
  CHECK(stepsUntilReady(ready, done) == 1 + static_cast<int>(kRuleCoefficientCount) + 1);  // generator, rules, effort
  REQUIRE(done);
  CHECK(done->pad == sad);
  CHECK(ready.status() == SynthesisStatus::kReady);
  CHECK(ready.lastError().empty());
  for (double c : done->coefficients) CHECK(std::isfinite(c));
  CHECK(done->effort >= kEffortMin);
  CHECK(done->effort <= kEffortMax);
}

TEST_CASE("Edit synthesis: the same target again changes nothing; a new one is queued and follows", "[synthesis]") {
  EditSynthesis s = withBaseline(12);
  const Pad sad{-0.6f, -0.4f, -0.3f}, happy{0.8f, 0.5f, 0.15f};
  REQUIRE(s.request(sad, std::nullopt));
  CHECK_FALSE(s.request(sad, std::nullopt));  // already in progress
  CHECK(s.request(happy, std::nullopt));      // queued
  CHECK_FALSE(s.request(happy, std::nullopt));
  REQUIRE(s.queued() == happy);
  std::optional<SynthesizedEdit> first, second;
  stepsUntilReady(s, first);
  REQUIRE(first);
  CHECK(first->pad == sad);
  CHECK(s.status() == SynthesisStatus::kInProgress);  // the queued target started at once
  stepsUntilReady(s, second);
  REQUIRE(second);
  CHECK(second->pad == happy);
  CHECK_FALSE(s.request(happy, happy));  // the edit on screen
  CHECK(s.request(sad, happy));
  s.cancel();
  CHECK(s.status() == SynthesisStatus::kIdle);
  CHECK_FALSE(s.step().has_value());
}

TEST_CASE("Edit synthesis: coefficients left out of the fit stay 1 and take no stage", "[synthesis]") {
  const auto features = extractClipFeatures(makeSampleWalk()).value();
  const Pad sad{-0.6f, -0.4f, -0.3f};
  auto run = [&](const RuleFitMask& mask, bool effort) {
    EditSynthesisSettings settings;
    settings.fitEffort = effort;
    EditSynthesis s(test::shippedModels(), settings, mask);
    for (int k = 0; k < 12; ++k) s.recordBaseline(features[static_cast<std::size_t>(k)].features, EffortWindow{});
    REQUIRE(s.request(sad, std::nullopt));
    std::optional<SynthesizedEdit> done;
    const int steps = stepsUntilReady(s, done);
    REQUIRE(done);
    CHECK(steps == s.stageCount());
    return *done;
  };
  const SynthesizedEdit every = run(kFitEveryRule, true);
  const SynthesizedEdit beside = run(kFitRulesBesideLayer, true);
  for (std::size_t k = 0; k < kRuleCoefficientCount; ++k) {
    if (kFitRulesBesideLayer[k]) {
      CHECK(beside.coefficients[k] == every.coefficients[k]);  // each fit is independent of the others
    } else {
      CHECK(beside.coefficients[k] == 1.0);
    }
  }
  CHECK(beside.effort == every.effort);
  // Nothing to fit: the generator's stage finishes the edit.
  RuleFitMask none{};
  const SynthesizedEdit bare = run(none, false);
  for (double c : bare.coefficients) CHECK(c == 1.0);
  CHECK(bare.effort == 1.0);
  EditSynthesis s(test::shippedModels(), EditSynthesisSettings{}, kFitRulesBesideLayer);
  CHECK(s.stageCount() == 1 + 4 + 1);
  CHECK(s.fittedCoefficients() == kFitRulesBesideLayer);
}
