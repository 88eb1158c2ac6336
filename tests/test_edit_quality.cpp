// The edit's artifacts on captured motion: every neutral walk in the shared data restyled toward the six
// test emotions, each edit measured against its input (motion_quality.hpp); and the same edit on a rig
// with other conventions.
#include <catch2/catch.hpp>

#include <eemc/bvh.hpp>
#include <eemc/clip_restyler.hpp>
#include <eemc/emotion_labels.hpp>
#include <eemc/motion_quality.hpp>

#include "shared_data.hpp"
#include "shipped_models.hpp"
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

TEST_CASE("Edit quality: no hand in the body, no pop, no reversed limb, no sliding or sunken foot (every neutral walk)",
          "[quality][shared]") {
  // With the expression layer (the default) the IK does not pull a hand out against its continuity
  // limit (a pop); a hand may then stay deeper than the capture's for a while. Known open defect:
  // Afraid's folded forearms (the actor's) reach into the torso's keep-out on 4 % of frames on average,
  // 35 % on the worst (1 s) clip; this bound guards it from getting worse, rules only must stay at 0.
  REQUIRE(test::shippedModels()->hasExpressionLayer());
  const bool layer = GENERATE(true, false);
  ControllerSettings settings;
  settings.expression = layer;
  INFO((layer ? "expression layer + rules" : "rules only"));
  int edits = 0;
  for (const std::string& walk : neutralWalks()) {
    const BvhClip clip = readBvhFile(walk).value();
    for (const char* name : kTestEmotions) {
      const RestyleResult r = restyleClip(clip, test::shippedModels(), findEmotionPreset(name)->pad, settings).value();
      const ArtifactMeasures m = measureArtifacts(clip, r.clip).value();
      INFO(walk << " -> " << name << ": hands in body " << m.handsInBody << ", largest turn " << m.maxTurn << " deg (input "
                << m.maxTurnInput << "), reversed knees/elbows " << m.reversedKnees << "/" << m.reversedElbows << ", slide " << m.footSlide
                << " m/s (input " << m.footSlideInput << "), below ground " << m.feetBelowGround << " (input " << m.feetBelowGroundInput
                << "), root path " << m.rootPath << " m, bone stretch " << m.boneStretch << " m");
      CHECK(m.handsInBody <= (layer ? 0.40 : 0.0));
      CHECK(m.maxTurn <= m.maxTurnInput + 5.0);
      CHECK(m.reversedKnees == 0);
      CHECK(m.reversedElbows == 0);
      CHECK(m.footSlide <= 1.10 * m.footSlideInput);
      CHECK(m.feetBelowGround <= m.feetBelowGroundInput + 0.01);
      CHECK(m.rootPath <= 0.01);
      CHECK(m.boneStretch < 1e-6);
      CHECK(r.hingeViolations == 0);
      ++edits;
    }
  }
  CHECK(edits >= 120);
}

TEST_CASE("Edit quality: a captured walk edited on a rig with turned bind frames, CMU names, Z up and inches", "[quality][shared][rigs]") {
  const BvhClip clip = readBvhFile(test::sharedClip("dataset-1_walk_normal_001.bvh")).value();
  const Skeleton& s = clip.skeleton;
  const test::RigConversion c = test::convertRig(s, Axis::kZ, 0.0254, 23);
  ControllerSettings settings;
  settings.baselineCapacity = 60;
  auto a = EmotionController<Skeleton>::create(s, test::shippedModels(), settings).value();
  auto b = EmotionController<test::TestRig>::create(c.rig, test::shippedModels(), settings).value();
  // Everything but the head: the neck pitch is measured from the rest pose, which the bind rotations
  // change (engine rest poses are a separate convention).
  std::vector<bool> compared(static_cast<std::size_t>(s.jointCount()), true);
  const int neck = s.roleJoint(Role::kNeck);
  for (int j = 0; j < s.jointCount(); ++j)
    for (int k = s.parent(j); k >= 0; k = s.parent(k))
      if (k == neck) compared[static_cast<std::size_t>(j)] = false;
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
    for (int j = 0; j < s.jointCount(); ++j)
      if (compared[static_cast<std::size_t>(j)]) worst = std::max(worst, glm::length(pa[j] - pb[j]));
    edited += a.lastFrame().edited;
  }
  INFO("largest joint difference " << worst << " m over " << edited << " edited frames");
  CHECK(edited > clip.frameCount);
  CHECK(worst < 1e-5);
  CHECK(a.coefficients() == b.coefficients());
}
