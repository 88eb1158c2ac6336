// classifyClipFinal: a whole clip's clip-final reading, and its errors.
#include <catch2/catch.hpp>

#include <eemc/clip_classification.hpp>
#include <eemc/emotion_labels.hpp>

#include "support/shared_data.hpp"
#include "support/shipped_models.hpp"

using namespace eemc;

TEST_CASE("Clip classification: an actor's sad walk reads closer to Sad than the same actor's neutral walk", "[classifier][shared-data]") {
  const auto models = test::shippedModels();
  const Pad sad = findEmotionPreset("sad")->pad;
  const Pad neutralWalk = classifyClipFinal(test::readSharedClip("dataset-1_walk_normal_001.bvh"), *models).value();
  const Pad sadWalk = classifyClipFinal(test::readSharedClip("dataset-1_walk_sad_001.bvh"), *models).value();
  CHECK(isValidPad(neutralWalk));
  CHECK(padDistance(sadWalk, sad) < padDistance(neutralWalk, sad));
}

TEST_CASE("Clip classification: a clip without the roles is an error, not a reading", "[classifier][errors]") {
  BvhClip clip;
  JointDesc lone;
  lone.name = "Hips";
  clip.skeleton = Skeleton::create({lone}).value();
  clip.frameCount = 2;
  clip.frameTime = 1.0 / 30.0;
  const auto r = classifyClipFinal(clip, *test::shippedModels());
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.error().message, Catch::Contains("roles"));
}
