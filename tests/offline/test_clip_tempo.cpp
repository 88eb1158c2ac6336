// Tempo for whole clips: retiming, step-length scaling with planted feet, and both from a suggestion.
#include <cmath>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/offline/clip_tempo.hpp>
#include <eemc/offline/expression_cues.hpp>
#include <eemc/offline/motion_quality.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/shared_data.hpp"

using namespace eemc;

namespace {
double cue(const ExpressionCues& c, ExpressionCue k) { return c[static_cast<std::size_t>(k)]; }
}  // namespace

TEST_CASE("Step length: shorter and longer steps at the same cadence, planted feet stay planted", "[tempo]") {
  for (const char* name : {"dataset-1_walk_normal_001.bvh", "dataset-2_walk_normal_001.bvh"}) {
    INFO(name);
    const BvhClip clip = readBvhFile(test::sharedClip(name)).value();
    const ExpressionCues in = measureExpressionCues(clip).value();
    for (double ratio : {0.7, 1.3}) {
      INFO("ratio " << ratio);
      const BvhClip scaled = scaleStepLength(clip, ratio).value();
      REQUIRE(scaled.frameCount == clip.frameCount);
      CHECK(scaled.frameTime == clip.frameTime);
      const ExpressionCues out = measureExpressionCues(scaled).value();
      CHECK(cue(out, ExpressionCue::kStepLength) / cue(in, ExpressionCue::kStepLength) == Approx(ratio).margin(0.03));
      CHECK(cue(out, ExpressionCue::kSpeed) / cue(in, ExpressionCue::kSpeed) == Approx(ratio).margin(0.03));
      CHECK(std::abs(cue(out, ExpressionCue::kCadence) - cue(in, ExpressionCue::kCadence)) < 3.0);  // steps per minute
      CHECK(std::abs(cue(out, ExpressionCue::kStanceWidth) - cue(in, ExpressionCue::kStanceWidth)) < 0.02);
      const ArtifactMeasures m = measureArtifacts(clip, scaled).value();
      CHECK(m.footSlide <= 1.10 * m.footSlideInput);
      CHECK(m.feetBelowGround <= m.feetBelowGroundInput);
      CHECK(m.boneStretch < 1e-6);
      CHECK(m.reversedKnees == 0);
      CHECK(m.maxTurn <= m.maxTurnInput + 5.0);
    }
  }
}

TEST_CASE("Step length: ratio 1 is the clip itself; bad ratios are errors", "[tempo]") {
  const BvhClip clip = makeSampleWalk();
  const BvhClip same = scaleStepLength(clip, 1.0).value();
  CHECK(same.values == clip.values);
  for (double bad : {0.0, 0.2, 5.0, std::nan(""), -1.0}) {
    const auto r = scaleStepLength(clip, bad);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().message.find("ratio") != std::string::npos);
  }
}

TEST_CASE("applyTempo: cadence by the playback rate, speed by rate times step length", "[tempo]") {
  const BvhClip clip = readBvhFile(test::sharedClip("dataset-1_walk_normal_001.bvh")).value();
  const ExpressionCues in = measureExpressionCues(clip).value();
  TempoSuggestion t;
  t.playbackRate = 0.6;
  t.stepLengthScale = 0.7;
  t.speedScale = 0.42;
  const BvhClip timed = applyTempo(clip, t).value();
  const ExpressionCues out = measureExpressionCues(timed).value();
  CHECK(cue(out, ExpressionCue::kCadence) / cue(in, ExpressionCue::kCadence) == Approx(0.6).margin(0.03));
  CHECK(cue(out, ExpressionCue::kSpeed) / cue(in, ExpressionCue::kSpeed) == Approx(0.42).margin(0.03));
  CHECK(cue(out, ExpressionCue::kStepLength) / cue(in, ExpressionCue::kStepLength) == Approx(0.7).margin(0.03));
}
