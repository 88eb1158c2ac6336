// restyleClip, the offline edit of a whole clip: what it returns beside the edited clip, and its errors.
#include <cmath>

#include <catch2/catch.hpp>

#include <eemc/models/emotion_labels.hpp>
#include <eemc/offline/clip_classification.hpp>
#include <eemc/offline/clip_restyler.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/shared_data.hpp"
#include "support/shipped_models.hpp"

using namespace eemc;

TEST_CASE("Restyle: the edited clip keeps the input's hierarchy and timing; before is the input's reading", "[restyle]") {
  const BvhClip clip = makeSampleWalk();
  const Pad sad = findEmotionPreset("Sad")->pad;
  const RestyleResult r = restyleClip(clip, test::shippedModels(), sad).value();
  CHECK(r.clip.frameCount == clip.frameCount);
  CHECK(r.clip.frameTime == clip.frameTime);
  REQUIRE(r.clip.skeleton.jointCount() == clip.skeleton.jointCount());
  for (int j = 0; j < clip.skeleton.jointCount(); ++j) CHECK(r.clip.skeleton.joint(j).name == clip.skeleton.joint(j).name);
  CHECK(r.clip.values.size() == clip.values.size());
  CHECK(r.clip.values != clip.values);  // it did edit
  CHECK(padDistance(r.before, classifyClipFinal(clip, *test::shippedModels()).value()) < 1e-6);
  CHECK(padDistance(r.after, classifyClipFinal(r.clip, *test::shippedModels()).value()) < 0.05);  // re-read from the written channels
  CHECK(padDistance(r.after, sad) < padDistance(r.before, sad));
  for (double c : r.coefficients) CHECK(std::isfinite(c));
}

TEST_CASE("Restyle: a target outside the PAD cube is refused", "[restyle][errors]") {
  const BvhClip clip = makeSampleWalk();
  const auto r = restyleClip(clip, test::shippedModels(), Pad{0.0f, 1.5f, 0.0f});
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.error().message, Catch::Contains("PAD"));
  CHECK_FALSE(restyleClip(clip, nullptr, Pad{}).ok());
}

TEST_CASE("Tempo: the restyle reports the suggestion, retimeClip plays the clip at it", "[expression][tempo]") {
  const BvhClip clip = makeSampleWalk();
  const auto r = restyleClip(clip, test::shippedModels(), findEmotionPreset("Sad")->pad).value();
  CHECK(r.tempo.playbackRate < 0.8);
  CHECK(r.tempo.speedScale < r.tempo.playbackRate);
  const BvhClip slow = retimeClip(clip, 0.5).value();
  CHECK(slow.frameCount == 2 * (clip.frameCount - 1) + 1);
  CHECK(slow.frameTime == clip.frameTime);
  for (int f = 0; f < clip.frameCount; f += 23) {
    const Pose a = clip.pose(f), b = slow.pose(2 * f);
    for (int j = 0; j < clip.skeleton.jointCount(); ++j) {
      CHECK(glm::length(a.translations[static_cast<std::size_t>(j)] - b.translations[static_cast<std::size_t>(j)]) < 1e-9);
      CHECK(std::abs(std::abs(glm::dot(a.rotations[static_cast<std::size_t>(j)], b.rotations[static_cast<std::size_t>(j)])) - 1.0) < 1e-9);
    }
  }
  CHECK_FALSE(retimeClip(clip, 0.0).ok());
  CHECK_FALSE(retimeClip(clip, std::nan("")).ok());
}

TEST_CASE("Restyle: a 1 s clip gets the coefficients its whole walk gets, and reads closer to its target", "[restyle][shared]") {
  // A short baseline once gave a wild neck-pitch fit (2.1-2.7 against 0.5-1.4) and edits that read
  // farther from their target than the input; beside the layer the head's pitch is not fitted and the
  // four fitted coefficients hardly depend on the baseline's length.
  const BvhClip walk = readBvhFile(test::sharedClip("dataset-2_walk_normal_002.bvh")).value();
  const int channels = walk.skeleton.channelCount(), frames = static_cast<int>(std::lround(1.0 / walk.frameTime));
  REQUIRE(walk.frameCount >= 7 * frames);
  for (const char* name : kTestEmotions) {
    const Pad target = findEmotionPreset(name)->pad;
    const RestyleResult whole = restyleClip(walk, test::shippedModels(), target).value();
    for (int start : {0, 3 * frames, 6 * frames}) {
      INFO(name << ", 1 s from frame " << start);
      BvhClip cut = walk;
      cut.frameCount = frames;
      cut.values.assign(walk.frame(start), walk.frame(start) + static_cast<std::ptrdiff_t>(frames) * channels);
      const RestyleResult r = restyleClip(cut, test::shippedModels(), target).value();
      for (std::size_t k = 0; k < kRuleCoefficientCount; ++k) {
        if (kFitRulesBesideLayer[k]) {
          CHECK(std::abs(r.coefficients[k] - whole.coefficients[k]) < 0.1);
        } else {
          CHECK(r.coefficients[k] == 1.0);
        }
      }
      CHECK(padDistance(r.after, target) < padDistance(r.before, target));
    }
  }
}
