// RightHandedView: a left-handed rig's coordinates mirrored into a right-handed description of the
// same body (and back), rest pose and poses alike.
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/core/pose.hpp>
#include <eemc/core/right_handed_view.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/test_rigs.hpp"

using namespace eemc;

TEST_CASE("RightHandedView: the mirror is its own inverse, and forward kinematics commutes with it", "[rigs][handedness]") {
  const BvhClip clip = makeSampleWalk();
  for (Axis up : {Axis::kY, Axis::kZ}) {
    INFO("up " << static_cast<int>(up));
    const test::RigConversion c = test::convertRig(clip.skeleton, up, 0.01, 9, Handedness::kLeft);
    const RightHandedView<test::TestRig> view(c.rig);
    REQUIRE(view.mirrors());
    CHECK(view.mirroredAxis() == (up == Axis::kZ ? 1 : 2));
    const Pose native = test::toRig(c, clip.pose(17));
    Pose mirrored(native.jointCount()), back(native.jointCount());
    view.mirrorPose(native.translations, native.rotations, mirrored.translations, mirrored.rotations);
    view.mirrorPose(mirrored.translations, mirrored.rotations, back.translations, back.rotations);
    for (int j = 0; j < native.jointCount(); ++j) {
      CHECK(glm::length(back.translations[j] - native.translations[j]) == 0.0);
      CHECK(glm::length(Vec3(back.rotations[j].x, back.rotations[j].y, back.rotations[j].z) -
                        Vec3(native.rotations[j].x, native.rotations[j].y, native.rotations[j].z)) == 0.0);
    }
    // The view's body is the native body seen in the mirror: every joint where the mirror puts it.
    std::vector<Vec3> wpNative(native.jointCount()), wpView(native.jointCount());
    std::vector<Quat> wrNative(native.jointCount()), wrView(native.jointCount());
    forwardKinematics(c.rig, native, wpNative, wrNative);
    forwardKinematics(view, mirrored, wpView, wrView);
    double worst = 0.0;
    for (int j = 0; j < native.jointCount(); ++j) worst = std::max(worst, glm::length(wpView[j] - view.mirror(wpNative[j])));
    CHECK(worst < 1e-9);
    // And its rest pose is the mirrored rest pose.
    const Pose rest = restPose(view);
    forwardKinematics(view, rest, wpView, wrView);
    forwardKinematics(c.rig, restPose(c.rig), wpNative, wrNative);
    worst = 0.0;
    for (int j = 0; j < native.jointCount(); ++j) worst = std::max(worst, glm::length(wpView[j] - view.mirror(wpNative[j])));
    CHECK(worst < 1e-9);
  }
}

TEST_CASE("RightHandedView: a right-handed rig's view changes nothing", "[rigs][handedness]") {
  const BvhClip clip = makeSampleWalk();
  const test::RigConversion c = test::convertRig(clip.skeleton, Axis::kZ, 0.0254, 4);
  const RightHandedView<test::TestRig> view(c.rig);
  CHECK_FALSE(view.mirrors());
  const Pose native = test::toRig(c, clip.pose(5));
  Pose out(native.jointCount());
  view.mirrorPose(native.translations, native.rotations, out.translations, out.rotations);
  CHECK(out.translations == native.translations);
  CHECK(out.rotations == native.rotations);
  for (int j = 0; j < native.jointCount(); ++j) CHECK(view.restOffset(j) == c.rig.restOffset(j));
}
