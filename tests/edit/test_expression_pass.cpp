// The expression pass: the gait phase it follows, what it applies for the edits it is given, and what it
// keeps for the IK (the pose as captured, the tempo suggestion).
#include <eemc/edit/expression_pass.hpp>

#include <memory>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/models/emotion_labels.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/shipped_models.hpp"

using namespace eemc;

namespace {

struct PassFixture {
  BvhClip clip = makeSampleWalk();
  std::shared_ptr<const ExpressionRig<Skeleton>> rig =
      std::make_shared<const ExpressionRig<Skeleton>>(ExpressionRig<Skeleton>::create(clip.skeleton).value());
  double bodyScale = bodyScaleOf(clip.skeleton);
  ExpressionPass<Skeleton> pass{rig, bodyScale, clip.skeleton.jointCount()};
  std::vector<Vec3> worldPos = std::vector<Vec3>(static_cast<std::size_t>(clip.skeleton.jointCount()));
  std::vector<Quat> worldRot = std::vector<Quat>(worldPos.size());
  PerRole<Vec3> roles{};
  HeadingFrame heading;

  // Observes frames [0, frames) and leaves frame frames-1's kinematics in worldPos/worldRot.
  Pose walk(int frames) {
    Pose pose;
    for (int f = 0; f < frames; ++f) {
      pose = clip.pose(f);
      forwardKinematics(clip.skeleton, pose, worldPos, worldRot);
      canonicalRolePositions(clip.skeleton, worldPos, roles);
      followHeadingFrame(roles, heading);
      pass.observe(roles, heading, f == 0 ? 0.0 : clip.frameTime);
    }
    return pose;
  }
};

Pad preset(const char* name) { return findEmotionPreset(name).value().pad; }

}  // namespace

TEST_CASE("Expression pass: no edit on screen applies nothing and suggests no tempo change", "[expression]") {
  PassFixture fx;
  Pose pose = fx.walk(60);
  const Pose before = pose;
  const auto noEdits = [](auto&&) {};
  CHECK_FALSE(fx.pass.apply(test::shippedModels()->expressionLayer(), ExpressionSettings{}, 1.0, noEdits, pose.translations, pose.rotations,
                            fx.worldPos, fx.worldRot, fx.heading, fx.bodyScale));
  CHECK(pose.rotations == before.rotations);
  CHECK(fx.pass.tempo().playbackRate == 1.0);
  CHECK(fx.pass.tempo().speedScale == 1.0);
}

TEST_CASE("Expression pass: an edit turns the pose, keeps the captured world positions and suggests the style's tempo", "[expression]") {
  PassFixture fx;
  Pose pose = fx.walk(120);
  REQUIRE(fx.pass.gaitPhase().stepping);  // two seconds of the sample walk: the phase is locked
  const std::vector<Vec3> world = fx.worldPos;
  const Pad sad = preset("Sad");
  const auto oneEdit = [&](auto&& visit) { visit(sad, 1.0); };
  const Pose before = pose;
  REQUIRE(fx.pass.apply(test::shippedModels()->expressionLayer(), ExpressionSettings{}, 1.0, oneEdit, pose.translations, pose.rotations, fx.worldPos,
                        fx.worldRot, fx.heading, fx.bodyScale));
  // The captured positions are the ones before the change; the world arrays follow the changed pose.
  REQUIRE(fx.pass.capturedWorld().size() == world.size());
  for (std::size_t j = 0; j < world.size(); ++j) CHECK(fx.pass.capturedWorld()[j] == world[j]);
  std::vector<Vec3> fresh(world.size());
  std::vector<Quat> freshRot(world.size());
  forwardKinematics(fx.clip.skeleton, pose, fresh, freshRot);
  double moved = 0.0;
  for (std::size_t j = 0; j < world.size(); ++j) {
    CHECK(glm::length(fresh[j] - fx.worldPos[j]) < 1e-9);
    moved = std::max(moved, glm::length(fresh[j] - world[j]));
  }
  CHECK(moved > 0.02);  // Sad lowers the head and trunk by centimetres
  CHECK(fx.pass.sample().weight > 0.0);
  // Sad walks slower than neutral (the actors' cadence and speed ratios below 1).
  CHECK(fx.pass.tempo().speedScale < 1.0);
  // Half the intensity moves the pose less.
  Pose half = before;
  fx.worldPos = world;
  forwardKinematics(fx.clip.skeleton, half, fx.worldPos, fx.worldRot);
  REQUIRE(fx.pass.apply(test::shippedModels()->expressionLayer(), ExpressionSettings{}, 0.5, oneEdit, half.translations, half.rotations, fx.worldPos,
                        fx.worldRot, fx.heading, fx.bodyScale));
  double movedHalf = 0.0;
  for (std::size_t j = 0; j < world.size(); ++j) movedHalf = std::max(movedHalf, glm::length(fx.worldPos[j] - world[j]));
  CHECK(movedHalf < moved);
  CHECK(movedHalf > 0.0);
}

TEST_CASE("Expression pass: reset() starts the phase again", "[expression]") {
  PassFixture fx;
  fx.walk(120);
  REQUIRE(fx.pass.gaitPhase().stepping);
  fx.pass.reset();
  CHECK_FALSE(fx.pass.gaitPhase().stepping);
}
