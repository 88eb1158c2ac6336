// Calibration to a character: its neutral reads Neutral, other readings shift with it, bad input is refused.
#include <eemc/analysis/neutral_calibration.hpp>

#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include <eemc/analysis/stream_classifier.hpp>
#include <eemc/offline/clip_classification.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/shipped_models.hpp"

using namespace eemc;

TEST_CASE("Neutral calibration: the character's neutral reading maps to the Neutral label, others shift with it", "[classifier][calibration]") {
  const Pad neutral = findEmotionLabel("neutral")->pad;
  const Pad proudLooking{0.45f, 0.25f, 0.2f};  // another studio's neutral walk, read through our actors
  const NeutralCalibration c = NeutralCalibration::fromNeutralReading(proudLooking).value();
  CHECK(padDistance(c.apply(proudLooking), neutral) < 1e-6);
  CHECK_FALSE(c.identity());
  const Pad sadder{0.0f, -0.2f, -0.1f};
  const Pad shifted = c.apply(sadder);
  CHECK(shifted.p == Approx(sadder.p + neutral.p - proudLooking.p));
  CHECK(shifted.a == Approx(sadder.a + neutral.a - proudLooking.a));
  CHECK(shifted.d == Approx(sadder.d + neutral.d - proudLooking.d));
  // The axes stay in range.
  const Pad edge = c.apply(Pad{-1.0f, -1.0f, -1.0f});
  CHECK(isValidPad(edge));
  CHECK(edge.p == -1.0f);
  CHECK(NeutralCalibration{}.identity());
  CHECK(NeutralCalibration{}.apply(sadder) == sadder);
}

TEST_CASE("Neutral calibration: a reading that is not a PAD is refused", "[classifier][calibration][errors]") {
  for (const Pad bad :
       {Pad{std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f}, Pad{0.0f, 1.5f, 0.0f}, Pad{0.0f, 0.0f, -std::numeric_limits<float>::infinity()}}) {
    auto c = NeutralCalibration::fromNeutralReading(bad);
    REQUIRE_FALSE(c.ok());
    CHECK_THAT(c.error().message, Catch::Contains("neutral reading must be a finite PAD"));
  }
}

TEST_CASE("Neutral calibration: a clip calibrated to itself reads Neutral, offline and streaming alike", "[classifier][calibration]") {
  const BvhClip walk = makeSampleWalk();
  const auto models = test::shippedModels();
  const NeutralCalibration c = calibrationFromNeutralClip(walk, *models).value();
  const Pad raw = classifyClipFinal(walk, *models).value();
  const Pad calibrated = classifyClipFinal(walk, *models, c).value();
  // The reading is shifted after the clip-final rule: the clip calibrated to itself reads the Neutral label.
  CHECK(padDistance(calibrated, findEmotionLabel("neutral")->pad) < 1e-6);
  CHECK(padDistance(raw, calibrated) > 0.0);
  // A stream with the same calibration reads the same.
  const RoleTrack track = roleTrackOf(walk).value();
  StreamClassifier stream(LmaFeatureExtractor::create(track.bodyScale, track.restSpine).value(), models->classifierContextWindows());
  stream.setCalibration(c);
  for (std::size_t f = 0; f < track.frames.size(); ++f) stream.push(track.frames[f], f == 0 ? 0.0 : track.frameTime, *models);
  CHECK(padDistance(stream.clipFinal(), calibrated) < 1e-6);
  CHECK(nearestEmotionLabel(stream.clipFinal()).label->display == "Neutral");
}
