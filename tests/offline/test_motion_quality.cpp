// Artifact measures (motion_quality.hpp): each finds the artifact it names when one is put into a clip,
// and finds nothing in the clip itself.
#include <catch2/catch.hpp>

#include <eemc/offline/motion_quality.hpp>
#include <eemc/offline/sample_motion.hpp>

using namespace eemc;

namespace {

// The sample walk with `change` applied to frames [from, to).
template <class F>
BvhClip edited(const BvhClip& clip, int from, int to, F&& change) {
  BvhClip out = clip;
  for (int f = from; f < to; ++f) {
    Pose p = clip.pose(f);
    change(p, f);
    out.setFrameFromPose(f, p);
  }
  return out;
}

}  // namespace

TEST_CASE("Motion quality: an unedited clip has no artifacts", "[quality]") {
  const BvhClip clip = makeSampleWalk();
  const ArtifactMeasures m = measureArtifacts(clip, clip).value();
  CHECK(m.frames == clip.frameCount);
  CHECK(m.handsInBody == 0.0);
  CHECK(m.maxTurn == Approx(m.maxTurnInput));
  CHECK(m.maxTurnExcess == Approx(0.0).margin(1e-9));
  CHECK(m.reversedKnees == 0);
  CHECK(m.reversedElbows == 0);
  CHECK(m.offHingeKnees == m.offHingeKneesInput);
  CHECK(m.offHingeElbows == m.offHingeElbowsInput);
  CHECK(m.offHingeKnees + m.offHingeElbows < 0.05);
  CHECK(m.footSlide == Approx(m.footSlideInput));
  CHECK(m.feetBelowGround == m.feetBelowGroundInput);
  CHECK(m.rootPath == 0.0);
  CHECK(m.boneStretch < 1e-9);
  CHECK(m.plantedShift < 1e-12);
}

TEST_CASE("Motion quality: each artifact put into a clip is found", "[quality]") {
  const BvhClip clip = makeSampleWalk();
  const Skeleton& s = clip.skeleton;
  const int upperArm = s.findJoint("UpperArm_L"), lowerArm = s.findJoint("LowerArm_L"), knee = s.findJoint("LowerLeg_R");
  SECTION("a hand inside the body") {
    // The left arm turned in by 20 degrees on frames 20-39: as it swings, the wrist passes through the
    // thighs on some of them (7 here).
    const BvhClip e =
        edited(clip, 20, 40, [&](Pose& p, int) { p.rotations[upperArm] = axisAngle(Vec3(0, 0, 1), degToRad(-20.0)) * p.rotations[upperArm]; });
    const ArtifactMeasures m = measureArtifacts(clip, e).value();
    CHECK(m.handsInBody * clip.frameCount >= 5.0);
    CHECK(m.handsInBody <= 20.0 / clip.frameCount);
  }
  SECTION("a joint that spins in one frame") {
    const BvhClip e =
        edited(clip, 30, 31, [&](Pose& p, int) { p.rotations[lowerArm] = axisAngle(Vec3(0, 1, 0), degToRad(40.0)) * p.rotations[lowerArm]; });
    const ArtifactMeasures m = measureArtifacts(clip, e).value();
    CHECK(m.maxTurnExcess > 30.0);
    CHECK(m.maxTurn > m.maxTurnInput + 30.0);
  }
  SECTION("a knee bent the wrong way") {
    const BvhClip e = edited(clip, 0, clip.frameCount, [&](Pose& p, int) {
      p.rotations[knee] = glm::conjugate(p.rotations[knee]) * axisAngle(Vec3(1, 0, 0), degToRad(-15.0));
    });
    const ArtifactMeasures m = measureArtifacts(clip, e).value();
    CHECK(m.reversedKnees > clip.frameCount / 2);
    CHECK(m.reversedElbows == 0);
  }
  SECTION("an elbow bent sideways, off its hinge") {
    // The forearm turned 80 degrees about the upper arm's long axis and bent 40 degrees: the elbow now
    // folds in a plane the input's never does.
    const BvhClip e = edited(clip, 0, clip.frameCount, [&](Pose& p, int) {
      p.rotations[lowerArm] = axisAngle(Vec3(1, 0, 0), degToRad(40.0)) * axisAngle(Vec3(0, 1, 0), degToRad(80.0)) * p.rotations[lowerArm];
    });
    const ArtifactMeasures m = measureArtifacts(clip, e).value();
    CHECK(m.offHingeElbows > 0.25);  // one of the two elbows on most frames
    CHECK(m.offHingeElbows > m.offHingeElbowsInput + 0.25);
    CHECK(m.offHingeKnees == m.offHingeKneesInput);
  }
  SECTION("feet under the ground, and a moved root") {
    const BvhClip e = edited(clip, 0, clip.frameCount, [&](Pose& p, int) { p.translations[0] += Vec3(0.02, -0.05, 0.0); });
    const ArtifactMeasures m = measureArtifacts(clip, e).value();
    CHECK(m.feetBelowGround > 0.5);
    CHECK(m.feetBelowGroundInput < 0.5);
    CHECK(m.rootPath == Approx(0.02).margin(1e-9));
  }
  SECTION("a stretched bone and a sliding planted foot") {
    // The sample walk's joints have no position channels; give them some so a bone can stretch.
    std::vector<JointDesc> joints;
    for (int j = 0; j < s.jointCount(); ++j) {
      JointDesc d = s.joint(j);
      if (j > 0) d.channels.insert(d.channels.begin(), {Channel::kXposition, Channel::kYposition, Channel::kZposition});
      joints.push_back(d);
    }
    BvhClip positioned;
    positioned.skeleton = Skeleton::create(joints, s.canonicalFrame()).value();
    positioned.frameCount = clip.frameCount;
    positioned.frameTime = clip.frameTime;
    positioned.metresPerFileUnit = clip.metresPerFileUnit;
    positioned.values.assign(static_cast<std::size_t>(clip.frameCount) * positioned.skeleton.channelCount(), 0.0);
    for (int f = 0; f < clip.frameCount; ++f) positioned.setFrameFromPose(f, clip.pose(f));
    const int shin = s.findJoint("Foot_L");
    const BvhClip e = edited(positioned, 0, clip.frameCount, [&](Pose& p, int f) {
      p.translations[shin] *= 1.1;
      p.translations[0].x += 0.03 * f;  // the whole body drifts sideways at 0.9 m/s
    });
    const ArtifactMeasures m = measureArtifacts(positioned, e).value();
    CHECK(m.boneStretch == Approx(0.1 * glm::length(clip.pose(0).translations[shin])).margin(1e-6));
    CHECK(m.footSlide > m.footSlideInput + 0.1);
  }
  CHECK_FALSE(measureArtifacts(clip, makeSampleWalk({.seconds = 2.0})).ok());  // another frame count
}

TEST_CASE("Motion quality: foot clearance is how high the ankles lift, not how far they travel", "[quality]") {
  // Synthetic ankles: one lifts 8 cm once a second while stepping forward, the other slides along the floor.
  RoleTrack t;
  t.frameTime = 1.0 / 30.0;
  t.bodyScale = 0.8;
  for (int f = 0; f < 90; ++f) {
    PerRole<Vec3> r{};
    const double s = f * t.frameTime;
    r[index(Role::kLeftAnkle)] = Vec3(-0.1, 0.08 + 0.08 * std::max(0.0, std::sin(2.0 * kPi * s)), 1.4 * s);
    r[index(Role::kRightAnkle)] = Vec3(0.1, 0.08, 1.4 * s);
    t.frames.push_back(r);
  }
  const double c = footClearance(t);
  INFO("clearance " << c << " m");
  CHECK(c == Approx(0.5 * 0.08).margin(0.004));  // one ankle lifts 8 cm, the other 0
  CHECK(footSkating(t) > 1.0);                   // the floor-bound ankle glides at the walking speed
  // A walk's own clearance is that of its lifting feet: the sample walk lifts them several centimetres.
  const RoleTrack walk = roleTrackOf(makeSampleWalk()).value();
  CHECK(footClearance(walk) > 0.03);
  CHECK(footClearance(RoleTrack{}) == 0.0);
}
