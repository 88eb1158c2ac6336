// classifyClipFinal: a whole clip's clip-final reading, and its errors.
#include <tuple>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/core/right_handed_view.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/offline/clip_classification.hpp>

#include "support/shared_data.hpp"
#include "support/shipped_models.hpp"
#include "support/test_rigs.hpp"

using namespace eemc;

TEST_CASE("Clip classification: an actor's sad walk reads closer to Sad than the same actor's neutral walk", "[classifier][shared-data]") {
  const auto models = test::shippedModels();
  const Pad sad = findEmotionPreset("sad")->pad;
  const Pad neutralWalk = classifyClipFinal(test::readSharedClip("dataset-1_walk_normal_001.bvh"), *models).value();
  const Pad sadWalk = classifyClipFinal(test::readSharedClip("dataset-1_walk_sad_001.bvh"), *models).value();
  // A role track reads as the clip it came from.
  const Pad fromTrack = classifyClipFinal(roleTrackOf(test::readSharedClip("dataset-1_walk_sad_001.bvh")).value(), *models).value();
  CHECK(padDistance(fromTrack, sadWalk) == 0.0);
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

TEST_CASE("Clip classification: an engine rig (CMU names, Z up, inches, turned bind frames) reads as the clip", "[classifier][shared-data]") {
  const auto models = test::shippedModels();
  for (const char* name : {"dataset-1_walk_sad_001.bvh", "dataset-2_walk_active_001.bvh"}) {
    INFO(name);
    const BvhClip clip = test::readSharedClip(name);
    const Pad original = classifyClipFinal(clip, *models).value();
    for (const auto& [up, unit, hand] : {std::tuple{Axis::kZ, 0.0254, Handedness::kRight}, std::tuple{Axis::kY, 0.01, Handedness::kLeft}}) {
      const test::RigConversion c = test::convertRig(clip.skeleton, up, unit, 7, hand);
      const RightHandedView<test::TestRig> view(c.rig);  // a left-handed rig is read through its mirror, as the controller does
      auto extractor = lmaFeatureExtractorFor(view).value();
      std::vector<Vec3> wp(static_cast<std::size_t>(c.rig.jointCount()));
      std::vector<Quat> wr(wp.size());
      FeatureContext context(models->classifierContextWindows());
      ClipFinalPad final;
      for (int f = 0; f < clip.frameCount; ++f) {
        Pose native = test::toRig(c, clip.pose(f)), seen(native.jointCount());
        view.mirrorPose(native.translations, native.rotations, seen.translations, seen.rotations);
        auto closed = pushPose(extractor, view, std::span<const Vec3>(seen.translations), std::span<const Quat>(seen.rotations),
                               f == 0 ? 0.0 : clip.frameTime, wp, wr);
        REQUIRE(closed.ok());
        if (!*closed) continue;
        context.add(extractor.keyframe().features);
        final.add(models->classify(extractor.keyframe().features, context.mean()));
      }
      CHECK(padDistance(final.value(), original) < 1e-3);
    }
  }
}
