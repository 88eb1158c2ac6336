// A stream classified as it plays: a keyframe every 1/6 s, its PAD in the live and clip-final
// estimates, status from stopped to finished; a features-only stream reads nothing.
#include <cmath>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <eemc/analysis/stream_classifier.hpp>
#include <eemc/offline/clip_classification.hpp>
#include <eemc/offline/role_track.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/shipped_models.hpp"

using namespace eemc;

TEST_CASE("Stream classifier: keyframes every 1/6 s, stopped -> in progress -> finished, the clip-final of the clip", "[classifier]") {
  const BvhClip clip = makeSampleWalk();
  const RoleTrack track = roleTrackOf(clip).value();
  const auto models = test::shippedModels();
  StreamClassifier stream(LmaFeatureExtractor::create(track.bodyScale, track.restSpine).value(), models->classifierContextWindows());
  CHECK(stream.classification().status == ClassificationStatus::kStopped);
  int keyframes = 0;
  for (std::size_t f = 0; f < track.frames.size(); ++f) {
    if (stream.push(track.frames[f], f == 0 ? 0.0 : track.frameTime, *models)) ++keyframes;
    const Classification c = stream.classification();
    CHECK(c.keyframes == keyframes);
    CHECK(c.status == (keyframes == 0                                           ? ClassificationStatus::kStopped
                       : keyframes < static_cast<int>(LivePadEstimate::kWindow) ? ClassificationStatus::kInProgress
                                                                                : ClassificationStatus::kFinished));
    if (c.status != ClassificationStatus::kFinished) CHECK_FALSE(c.sure);
    if (c.status != ClassificationStatus::kFinished) CHECK_FALSE(c.stableSure);
    CHECK((c.stableLabel != nullptr) == (keyframes > 0));  // the held emotion, from the first keyframe on
  }
  const double seconds = track.frameTime * static_cast<double>(track.frames.size() - 1);
  CHECK(keyframes == static_cast<int>(seconds * 6.0 + 1e-9));
  REQUIRE(keyframes >= static_cast<int>(LivePadEstimate::kWindow));
  // Streaming gives what the whole-clip path gives.
  const Pad offline = classifyClipFinal(clip, *models).value();
  CHECK(padDistance(stream.clipFinal(), offline) < 1e-6);
  CHECK(stream.classification().nearest.label != nullptr);
  // The confidence: the live reading's label margin and spread; sure only when finished and clear.
  const Classification c = stream.classification();
  CHECK(c.labelMargin == Approx(labelMargin(c.live)));
  CHECK(c.labelMargin >= 0.0);
  CHECK(c.spread >= 0.0);
  CHECK(c.spread < 0.5);
  CHECK(c.sure == (c.labelMargin >= kSureLabelMargin));
  // With hysteresis: a steady walk's reading holds one of the emotions it came near, sure no more often.
  REQUIRE(c.stableLabel != nullptr);
  if (c.stableSure) CHECK(c.stableLabel->display == c.nearest.label->display);

  stream.reset();
  CHECK(stream.classification().status == ClassificationStatus::kStopped);
  CHECK(stream.classification().keyframes == 0);
  CHECK_FALSE(stream.classification().sure);
  CHECK(stream.classification().stableLabel == nullptr);
  CHECK(stream.classification().labelMargin == 0.0);
}

TEST_CASE("Stream classifier: a features-only stream closes the same keyframes and reads nothing", "[classifier]") {
  const BvhClip clip = makeSampleWalk();
  const RoleTrack track = roleTrackOf(clip).value();
  const auto models = test::shippedModels();
  const auto extractor = LmaFeatureExtractor::create(track.bodyScale, track.restSpine).value();
  StreamClassifier reading(extractor, models->classifierContextWindows()), quiet(extractor, models->classifierContextWindows(), false);
  CHECK_FALSE(quiet.classifies());
  int both = 0;
  for (std::size_t f = 0; f < track.frames.size(); ++f) {
    const double dt = f == 0 ? 0.0 : track.frameTime;
    const LmaKeyframe* a = reading.push(track.frames[f], dt, *models);
    const LmaKeyframe* b = quiet.push(track.frames[f], dt, *models);
    REQUIRE((a == nullptr) == (b == nullptr));
    if (a) {
      CHECK(a->features == b->features);
      ++both;
    }
  }
  CHECK(both > 0);
  CHECK(quiet.classification().status == ClassificationStatus::kStopped);
  CHECK(reading.classification().status == ClassificationStatus::kFinished);
}

TEST_CASE("Stream classifier: sure readings are right 95 % of the time on held-out clips", "[classifier][bundle]") {
  // The trainer scores every live reading of its held-out clips (models/metrics.json); the library's
  // threshold must be one of the margins it reports, and keep its promise there.
  std::ifstream in(std::string(EEMC_SOURCE_DIR) + "/models/metrics.json");
  REQUIRE(in);
  const auto m = nlohmann::json::parse(in);
  const auto& above = m["classifier"]["live_reliability"]["above"];
  bool found = false;
  for (const auto& a : above) {
    if (std::abs(a["margin"].get<double>() - kSureLabelMargin) > 1e-9) continue;
    found = true;
    CHECK(a["right"].get<double>() >= 0.95);
    CHECK(a["share_of_readings"].get<double>() >= 0.5);  // sure is the common case, not a rarity
  }
  CHECK(found);
  CHECK(m["classifier"]["live_reliability"]["readings"].get<int>() > 1000);
}
