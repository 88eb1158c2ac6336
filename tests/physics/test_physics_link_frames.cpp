// The physics links on a rig: which joint each link is, link frames with the rest turn taken out, the
// way back from link frames to a pose, the joints beyond the links, and rigs the links cannot map.
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/offline/sample_motion.hpp>
#include <eemc/physics/link_frames.hpp>

#include "support/test_rigs.hpp"

using namespace eemc;
using namespace eemc::physics;

namespace {

double maxRotationError(const RoleFrames& a, const RoleFrames& b) {
  double worst = 0;
  for (std::size_t l = 0; l < kLinkCount; ++l) worst = std::max(worst, physics::detail::rotationAngle(a.rot[l], b.rot[l]));
  return worst;
}
double maxPositionError(const RoleFrames& a, const RoleFrames& b) {
  double worst = 0;
  for (std::size_t l = 0; l < kLinkCount; ++l) worst = std::max(worst, glm::length(a.pos[l] - b.pos[l]));
  return worst;
}

}  // namespace

TEST_CASE("Physics link frames: each link is its role's joint, and at rest every link frame is unturned", "[physics]") {
  const BvhClip clip = makeSampleWalk();
  const Skeleton& sk = clip.skeleton;
  LinkFrames<Skeleton> frames(sk);
  REQUIRE(frames.mapRoles().ok());
  for (std::size_t l = 0; l < kLinkCount; ++l) {
    INFO("link " << l);
    CHECK(frames.joints()[l] == sk.roleJoint(kLinkRoles[l]));
    CHECK(frames.linkOfJoint(frames.joints()[l]) == static_cast<int>(l));
  }
  CHECK(frames.linkOfJoint(sk.findJoint("Spine")) == -1);
  CHECK(frames.restBodyScale() == Approx(bodyScaleOf(sk)));

  RoleFrames rest;
  frames.roleFrames(restPose(sk), rest);
  const PerRole<Vec3> restRoles = restRolePositions(sk);
  for (std::size_t l = 0; l < kLinkCount; ++l) {
    INFO("link " << l);
    CHECK(physics::detail::rotationAngle(rest.rot[l], Quat(1, 0, 0, 0)) < 1e-6);
    CHECK(glm::length(rest.pos[l] - restRoles[index(kLinkRoles[l])]) < 1e-12);
  }
}

TEST_CASE("Physics link frames: a pose comes back from its link frames; joints between links keep the base's", "[physics]") {
  const BvhClip clip = makeSampleWalk();
  const Skeleton& sk = clip.skeleton;
  LinkFrames<Skeleton> frames(sk);
  REQUIRE(frames.mapRoles().ok());
  const Pose p = clip.pose(40);
  RoleFrames fr;
  frames.roleFrames(p, fr);
  // On its own pose as the base: the same pose.
  Pose out = restPose(sk);
  frames.poseFromFrames(p, fr, out);
  for (int j = 0; j < sk.jointCount(); ++j) {
    INFO(sk.jointName(j));
    CHECK(physics::detail::rotationAngle(out.rotations[j], p.rotations[j]) < 1e-6);
  }
  CHECK(glm::length(out.translations[0] - p.translations[0]) < 1e-12);
  // On the rest pose: the spine and clavicles stay at rest, yet every non-fixed link gets the frame
  // asked for and the pelvis lands where it should.
  Pose onRest = restPose(sk);
  frames.poseFromFrames(onRest, fr, onRest);
  CHECK(physics::detail::rotationAngle(onRest.rotations[sk.findJoint("Spine")], Quat(1, 0, 0, 0)) < 1e-12);
  RoleFrames back;
  frames.roleFrames(onRest, back);
  for (std::size_t l = 0; l < kLinkCount; ++l) {
    INFO("link " << l);
    if (kLinkKinds[l] != JointKind::kFixed) CHECK(physics::detail::rotationAngle(back.rot[l], fr.rot[l]) < 1e-6);
  }
  CHECK(glm::length(back.pos[0] - fr.pos[0]) < 1e-12);
}

TEST_CASE("Physics link frames: on a rig with other bind frames, units, up axis and handedness the links move the same", "[physics]") {
  const BvhClip clip = makeSampleWalk();
  LinkFrames<Skeleton> original(clip.skeleton);
  REQUIRE(original.mapRoles().ok());
  const Pose p = clip.pose(25);
  RoleFrames want;
  original.roleFrames(p, want);
  for (Handedness hand : {Handedness::kRight, Handedness::kLeft}) {
    INFO((hand == Handedness::kLeft ? "left-handed" : "right-handed"));
    const test::RigConversion c = test::convertRig(clip.skeleton, Axis::kZ, 0.0254, 7, hand);
    LinkFrames<test::TestRig> rig(c.rig);
    REQUIRE(rig.mapRoles().ok());
    CHECK(rig.restBodyScale() == Approx(original.restBodyScale()).epsilon(1e-9));
    const Pose native = test::toRig(c, p);
    RoleFrames got;
    rig.roleFrames(native, got);
    CHECK(maxPositionError(got, want) < 1e-9);
    // A Z-up rig's rest frames keep its up axis's turn: the frames agree as turns from rest.
    RoleFrames rest;
    rig.roleFrames(test::toRig(c, restPose(clip.skeleton)), rest);
    RoleFrames fromRest = got;
    for (std::size_t l = 0; l < kLinkCount; ++l) fromRest.rot[l] = got.rot[l] * glm::conjugate(rest.rot[l]);
    CHECK(maxRotationError(fromRest, want) < 1e-6);
    // And back: the rig's own pose.
    Pose out = test::toRig(c, restPose(clip.skeleton));
    rig.poseFromFrames(native, got, out);
    RoleFrames again;
    rig.roleFrames(out, again);
    CHECK(maxPositionError(again, want) < 1e-9);
  }
}

TEST_CASE("Physics link frames: the joints beyond the links are the head and the toes, hands have none", "[physics]") {
  const BvhClip clip = makeSampleWalk();
  const Skeleton& sk = clip.skeleton;
  LinkFrames<Skeleton> frames(sk);
  REQUIRE(frames.mapRoles().ok());
  CHECK(frames.childJoint(2) == sk.findJoint("Head"));
  CHECK(frames.childJoint(5) == sk.findJoint("Toes_L"));
  CHECK(frames.childJoint(8) == sk.findJoint("Toes_R"));
  CHECK(frames.childJoint(11) == -1);  // the hand has only an end site
  CHECK(frames.childJoint(4) == -1);   // the knee's child is the ankle, a link itself

  const std::vector<Pose> poses = clip.poses();
  const LinkFrames<Skeleton>::ChildJoints children(frames, poses);
  CHECK(children.has(2));
  CHECK_FALSE(children.has(11));
  std::vector<Vec3> wp(static_cast<std::size_t>(sk.jointCount()));
  std::vector<Quat> wr(wp.size());
  forwardKinematics(sk, poses[30], wp, wr);
  const Vec3 head = canonicalFrameOf(sk).toCanonical(wp[static_cast<std::size_t>(sk.findJoint("Head"))]);
  CHECK(glm::length(children.at(2, 30) - head) < 1e-12);
  CHECK(glm::length(frames.jointPosition(poses[30], sk.findJoint("Head")) - head) < 1e-12);
}

TEST_CASE("Physics link frames: unmapped, shared and misplaced roles are refused, naming them", "[physics][errors]") {
  const BvhClip clip = makeSampleWalk();
  const test::RigConversion base = test::convertRig(clip.skeleton, Axis::kY, 1.0, 3);
  {
    test::RigConversion c = base;
    c.rig.roles[index(Role::kLeftElbow)] = -1;
    LinkFrames<test::TestRig> f(c.rig);
    const Status st = f.mapRoles();
    REQUIRE_FALSE(st.ok());
    CHECK(st.error().code == ErrorCode::kValidationError);
    CHECK(st.error().message == "physics: role " + std::string(roleName(Role::kLeftElbow)) + " is not mapped to a joint");
  }
  {
    test::RigConversion c = base;
    const int knee = c.rig.roles[index(Role::kRightKnee)];
    c.rig.roles[index(Role::kLeftKnee)] = knee;
    LinkFrames<test::TestRig> f(c.rig);
    const Status st = f.mapRoles();
    REQUIRE_FALSE(st.ok());
    CHECK(st.error().message == "physics: two roles map to joint " + std::to_string(knee));
  }
  {
    // The left ankle on the right toes: a joint that is not below the left knee.
    test::RigConversion c = base;
    const int toes = clip.skeleton.findJoint("Toes_R");
    c.rig.roles[index(Role::kLeftAnkle)] = toes;
    LinkFrames<test::TestRig> f(c.rig);
    const Status st = f.mapRoles();
    REQUIRE_FALSE(st.ok());
    CHECK_THAT(st.error().message, Catch::Contains("joint " + std::to_string(toes)) &&
                                       Catch::Contains("does not descend from the " + std::string(roleName(Role::kLeftKnee)) + " joint"));
  }
}
