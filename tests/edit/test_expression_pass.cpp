// The expression pass: the gait phase it follows, what it applies for the edits it is given, and what it
// keeps for the IK (the pose as captured, the tempo suggestion).
#include <eemc/edit/expression_pass.hpp>

#include <algorithm>
#include <array>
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

TEST_CASE("Expression pass: the suggested tempo is measured from the input's own pace", "[expression][tempo]") {
  const ExpressionLayer& shipped = test::shippedModels()->expressionLayer();
  std::array<ExpressionStyle, kLabelCount> styles;
  for (std::size_t l = 0; l < kLabelCount; ++l) styles[l] = shipped.style(l);
  auto withPace = [&](const NeutralPace& p) { return ExpressionLayer::fromStyles(styles, shipped.kernelWidth(), "test layer", p).value(); };
  // Two seconds of the sample walk, then one frame of the emotion's edit.
  auto suggest = [](const ExpressionLayer& layer, const char* emotion, bool fromPace) {
    PassFixture fx;
    Pose pose = fx.walk(120);
    const Pad target = preset(emotion);
    ExpressionSettings settings;
    settings.tempoFromInputPace = fromPace;
    REQUIRE(fx.pass.apply(
        layer, settings, 1.0, [&](auto&& visit) { visit(target, 1.0); }, pose.translations, pose.rotations, fx.worldPos, fx.worldRot, fx.heading,
        fx.bodyScale));
    return fx.pass.tempo();
  };
  PassFixture probe;
  probe.walk(120);
  const double cadence = probe.pass.inputCadence(), speed = probe.pass.inputSpeed();
  REQUIRE(cadence > 60.0);
  REQUIRE(cadence < 200.0);
  REQUIRE(speed > 0.3);  // the sample walk travels (body scales per second)
  const ExpressionLayer around = withPace({true, 0.95 * cadence, 1.05 * cadence, 0.95 * speed, 1.05 * speed});
  const ExpressionLayer allFaster = withPace({true, 1.5 * cadence, 2.0 * cadence, 1.5 * speed, 2.0 * speed});
  const ExpressionLayer allSlower = withPace({true, 0.5 * cadence, 0.6 * cadence, 0.5 * speed, 0.6 * speed});

  const TempoSuggestion sad = suggest(around, "Sad", false), happy = suggest(around, "Happy", false);
  REQUIRE(sad.playbackRate < 1.0);
  REQUIRE(sad.speedScale < 1.0);
  REQUIRE(happy.speedScale > 1.0);
  // A pace the actors' neutral walks also had: the emotion's ratios, exactly.
  const TempoSuggestion sadAround = suggest(around, "Sad", true);
  CHECK(sadAround.playbackRate == sad.playbackRate);
  CHECK(sadAround.speedScale == sad.speedScale);
  // Slower than every neutral walk (beyond the estimate's wander): Sad slows it only as far as it would
  // slow the slowest of them.
  const double low = 1.0 - ExpressionPass<Skeleton>::kPaceMargin, high = 1.0 + ExpressionPass<Skeleton>::kPaceMargin;
  const TempoSuggestion sadSlowInput = suggest(allFaster, "Sad", true);
  CHECK(sadSlowInput.playbackRate == Approx(std::min(1.0, low * 1.5 * sad.playbackRate)));
  CHECK(sadSlowInput.speedScale == Approx(std::min(1.0, low * 1.5 * sad.speedScale)));
  CHECK(sadSlowInput.stepLengthScale ==
        Approx(sad.stepLengthScale * (sadSlowInput.speedScale / sad.speedScale) / (sadSlowInput.playbackRate / sad.playbackRate)));
  CHECK(sadAround.stepLengthScale == sad.stepLengthScale);
  CHECK(sadSlowInput.speedScale > sad.speedScale);
  // ... and a fast input keeps Sad's ratios, while Happy speeds it up less (never slows it down).
  const TempoSuggestion sadFastInput = suggest(allSlower, "Sad", true), happyFastInput = suggest(allSlower, "Happy", true);
  CHECK(sadFastInput.speedScale == Approx(sad.speedScale));
  CHECK(happyFastInput.speedScale == Approx(std::max(1.0, high * 0.6 * happy.speedScale)));
  CHECK(happyFastInput.speedScale < happy.speedScale);
  // Happy on a slow input: its ratios.
  CHECK(suggest(allFaster, "Happy", true).speedScale == Approx(happy.speedScale));
}

TEST_CASE("Expression pass: before the input steps steadily its pace is not used", "[expression][tempo]") {
  const ExpressionLayer& shipped = test::shippedModels()->expressionLayer();
  std::array<ExpressionStyle, kLabelCount> styles;
  for (std::size_t l = 0; l < kLabelCount; ++l) styles[l] = shipped.style(l);
  // A neutral pace no walk has: every input is far slower.
  const ExpressionLayer layer = ExpressionLayer::fromStyles(styles, shipped.kernelWidth(), "test layer", {true, 300.0, 400.0, 10.0, 20.0}).value();
  const Pad sad = preset("Sad");
  auto suggestAfter = [&](int frames, bool fromPace) {
    PassFixture fx;
    Pose pose = fx.walk(frames);
    ExpressionSettings settings;
    settings.tempoFromInputPace = fromPace;
    REQUIRE(fx.pass.apply(
        layer, settings, 1.0, [&](auto&& visit) { visit(sad, 1.0); }, pose.translations, pose.rotations, fx.worldPos, fx.worldRot, fx.heading,
        fx.bodyScale));
    return fx.pass.tempo().speedScale;
  };
  CHECK(suggestAfter(1, true) == suggestAfter(1, false));
  CHECK(suggestAfter(120, true) == 1.0);  // capped: a slowing emotion never speeds the input up
  CHECK(suggestAfter(120, false) < 1.0);
}
