// The edit's artifacts on captured motion: every neutral walk in the shared data restyled toward the six
// test emotions, each edit measured against its input (motion_quality.hpp); and the same edit on a rig
// with other conventions.
#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/offline/clip_restyler.hpp>
#include <eemc/offline/expression_cues.hpp>
#include <eemc/offline/motion_quality.hpp>

#include "support/shared_data.hpp"
#include "support/shipped_models.hpp"
#include "support/test_rigs.hpp"

using namespace eemc;

namespace {

std::vector<std::string> neutralWalks() {
  std::vector<std::string> walks;
  for (const std::string& f : test::sharedBvhFiles())
    if (f.find("_walk_normal_") != std::string::npos) walks.push_back(f);
  REQUIRE(walks.size() >= 20);
  return walks;
}

}  // namespace

TEST_CASE("Edit quality: no hand in the body, no pop, no reversed limb, no sliding or sunken foot (every neutral walk)", "[quality][shared]") {
  // With the expression layer (the default) the IK does not pull a hand out against its continuity
  // limit (a pop); a hand may then stay deeper than the capture's for a while. Known open defect:
  // Afraid's folded forearms (the actor's) reach into the torso's keep-out on 2.6 % of frames on average,
  // 32 % on the worst (1 s) clip; this bound guards it from getting worse, rules only must stay at 0.
  REQUIRE(test::shippedModels()->hasExpressionLayer());
  const bool layer = GENERATE(true, false);
  ControllerSettings settings;
  settings.expression.enabled = layer;
  INFO((layer ? "expression layer + rules" : "rules only"));
  int edits = 0;
  for (const std::string& walk : neutralWalks()) {
    const BvhClip clip = readBvhFile(walk).value();
    for (const char* name : kTestEmotions) {
      const RestyleResult r = restyleClip(clip, test::shippedModels(), findEmotionPreset(name)->pad, settings).value();
      const ArtifactMeasures m = measureArtifacts(clip, r.clip).value();
      INFO(walk << " -> " << name << ": hands in body " << m.handsInBody << ", largest turn " << m.maxTurn << " deg (input " << m.maxTurnInput
                << "), reversed knees/elbows " << m.reversedKnees << "/" << m.reversedElbows << ", slide " << m.footSlide << " m/s (input "
                << m.footSlideInput << "), below ground " << m.feetBelowGround << " (input " << m.feetBelowGroundInput << "), root path "
                << m.rootPath << " m, bone stretch " << m.boneStretch << " m");
      CHECK(m.handsInBody <= (layer ? 0.40 : 0.0));
      CHECK(m.maxTurn <= m.maxTurnInput + 5.0);
      CHECK(m.reversedKnees == 0);
      CHECK(m.reversedElbows == 0);
      CHECK(m.footSlide <= 1.10 * m.footSlideInput);
      CHECK(m.feetBelowGround <= m.feetBelowGroundInput + 0.01);
      CHECK(m.rootPath <= 0.01);
      CHECK(m.boneStretch < 1e-6);
      CHECK(r.hingeViolations == 0);
      if (layer) {  // every actor bends the elbows more than the neutral walk: no edit may straighten them
        constexpr auto elbow = static_cast<std::size_t>(ExpressionCue::kElbowFlexion);
        const double input = measureExpressionCues(clip).value()[elbow];
        const double edit = measureExpressionCues(r.clip).value()[elbow];
        INFO("elbow flexion " << edit << " deg (input " << input << ")");
        CHECK(edit >= input - kExpressionCues[elbow].threshold);
      }
      ++edits;
    }
  }
  CHECK(edits >= 120);
}

namespace {
// `undeclared`: the rig's coordinates are left-handed but its traits do not say so (the check then
// expects the edits to differ: what the declaration is for).
void checkSameEditOnRig(Axis up, double unit, Handedness hand, bool undeclared = false) {
  const BvhClip clip = readBvhFile(test::sharedClip("dataset-1_walk_normal_001.bvh")).value();
  const Skeleton& s = clip.skeleton;
  test::RigConversion c = test::convertRig(s, up, unit, 23, hand);
  if (undeclared) c.rig.hand = Handedness::kRight;
  INFO("up " << static_cast<int>(up) << ", " << unit << " m per unit, " << (hand == Handedness::kLeft ? "left" : "right") << "-handed");
  // With the layer (the default) and with the rules alone, whose neck pitch is measured from each
  // rig's own rest pose (SkeletonTraits::restRotation): every joint, the head included, agrees.
  for (bool expression : {true, false}) {
    if (undeclared && !expression) break;  // one run shows it
    INFO("expression layer " << (expression ? "on" : "off"));
    ControllerSettings settings;
    settings.synthesis.baselineCapacity = 60;
    settings.expression.enabled = expression;
    auto a = EmotionController<Skeleton>::create(s, test::shippedModels(), settings).value();
    auto b = EmotionController<test::TestRig>::create(c.rig, test::shippedModels(), settings).value();
    Pose in(s.jointCount()), outA(s.jointCount()), outB(s.jointCount());
    std::vector<Vec3> pa(s.jointCount()), pb(s.jointCount());
    std::vector<Quat> ra(s.jointCount()), rb(s.jointCount());
    double worst = 0.0;
    int edited = 0;
    for (int f = 0; f < 2 * clip.frameCount; ++f) {
      if (f == 60) {
        REQUIRE(a.setTargetPAD(findEmotionPreset("Sad")->pad).ok());
        REQUIRE(b.setTargetPAD(findEmotionPreset("Sad")->pad).ok());
      }
      clip.poseInto(f % clip.frameCount, in);
      if (f == clip.frameCount) {
        a.resetStream();
        b.resetStream();
      }
      REQUIRE(a.update(in, clip.frameTime, outA).ok());
      const Pose inB = test::toRig(c, in);
      Pose rigOut(s.jointCount());
      REQUIRE(b.update(inB, clip.frameTime, rigOut).ok());
      const Pose backB = test::fromRig(c, rigOut);
      forwardKinematics(s, outA, pa, ra);
      forwardKinematics(s, backB, pb, rb);
      for (int j = 0; j < s.jointCount(); ++j) worst = std::max(worst, glm::length(pa[j] - pb[j]));
      edited += a.lastFrame().edited;
    }
    INFO("largest joint difference " << worst << " m over " << edited << " edited frames");
    CHECK(edited > clip.frameCount);
    if (undeclared) {
      CHECK(worst > 0.02);
      continue;
    }
    CHECK(worst < 1e-5);
    CHECK(a.coefficients() == b.coefficients());
  }
}
}  // namespace

TEST_CASE("Edit quality: a captured walk edited on a rig with turned bind frames, CMU names, Z up and inches", "[quality][shared][rigs]") {
  checkSameEditOnRig(Axis::kZ, 0.0254, Handedness::kRight);
}

TEST_CASE("Edit quality: the same walk on a left-handed rig (Z up, centimetres, as Unreal) gives the same edit", "[quality][shared][rigs]") {
  checkSameEditOnRig(Axis::kZ, 0.01, Handedness::kLeft);
}

TEST_CASE("Edit quality: the same walk on a left-handed Y-up rig (as Unity) gives the same edit", "[quality][shared][rigs]") {
  checkSameEditOnRig(Axis::kY, 1.0, Handedness::kLeft);
}

TEST_CASE("Edit quality: a left-handed rig that does not declare it gets another edit", "[quality][shared][rigs]") {
  checkSameEditOnRig(Axis::kZ, 0.01, Handedness::kLeft, true);
}
