// Poses: validation of what a frame hands the library.
#include <cmath>

#include <catch2/catch.hpp>

#include <eemc/core/pose.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/test_rigs.hpp"

using namespace eemc;

TEST_CASE("Pose: validation names non-finite joints and size mismatches", "[skeleton][errors]") {
  const BvhClip clip = makeSampleWalk();
  Pose p = clip.pose(0);
  CHECK(validatePose(clip.skeleton, p.translations, p.rotations).ok());
  p.rotations[3].x = std::nan("");
  CHECK_THAT(validatePose(clip.skeleton, p.translations, p.rotations).error().message, Catch::Contains("joint 3 rotation"));
  p.rotations[3] = Quat(0, 0, 0, 0);
  CHECK_THAT(validatePose(clip.skeleton, p.translations, p.rotations).error().message,
             Catch::Contains("joint 3 rotation is not a unit quaternion (norm 0"));
  p.rotations[3] = Quat(1, 0, 0, 0);
  p.translations[2].y = -2e7;
  CHECK_THAT(validatePose(clip.skeleton, p.translations, p.rotations).error().message, Catch::Contains("joint 2 translation is beyond 1e7"));
  p.rotations.pop_back();
  CHECK_THAT(validatePose(clip.skeleton, p.translations, p.rotations).error().message, Catch::Contains("skeleton has 21 joints"));
}

TEST_CASE("Pose: the chest role sits by the spine's proportions, whichever joint a rig calls its chest", "[skeleton][roles]") {
  // A CMU-like spine, straight up: Hips, LowerBack, Spine, Spine1, Neck, bones of 0.1, 0.1, 0.1, 0.15 m.
  test::TestRig rig;
  rig.names = {"Hips", "LowerBack", "Spine", "Spine1", "Neck"};
  rig.parents = {-1, 0, 1, 2, 3};
  rig.offsets = {Vec3(0, 1, 0), Vec3(0, 0.1, 0), Vec3(0, 0.1, 0), Vec3(0, 0.1, 0), Vec3(0, 0.15, 0)};
  rig.rests.assign(5, Quat(1, 0, 0, 0));
  rig.roles.fill(0);
  rig.roles[index(Role::kNeck)] = 4;
  std::vector<Vec3> world(5);
  std::vector<Quat> worldRot(5);
  const Pose rest = restPose(rig);
  forwardKinematics(rig, rest.translations, rest.rotations, world, worldRot);
  const double expected = 1.0 + kChestSpineFraction * 0.45;  // between Spine (1.2) and Spine1 (1.3)
  for (int chest : {1, 2, 3}) {
    rig.roles[index(Role::kChest)] = chest;
    PerRole<Vec3> roles;
    canonicalRolePositions(rig, world, roles);
    CHECK(roles[index(Role::kChest)].y == Approx(expected).margin(1e-12));
    CHECK(roles[index(Role::kChest)].x == Approx(0.0).margin(1e-12));
  }
  // A bent spine: the point lies on the bent polyline, a bone's way between its joints.
  Pose bent = rest;
  bent.rotations[2] = axisAngle(Vec3(1, 0, 0), 0.5);
  forwardKinematics(rig, bent.translations, bent.rotations, world, worldRot);
  PerRole<Vec3> roles;
  canonicalRolePositions(rig, world, roles);
  const double w = (kChestSpineFraction * 0.45 - 0.2) / 0.1;
  const Vec3 onBone = world[2] + w * (world[3] - world[2]);
  CHECK(glm::length(roles[index(Role::kChest)] - onBone) < 1e-12);
}

TEST_CASE("Pose: on Bandai-Namco rigs the chest role is the Chest joint, to the last bit", "[skeleton][roles]") {
  const BvhClip clip = makeSampleWalk();  // the bundled walk: Bandai names, a Chest 0.3 mm from the proportion
  const Skeleton& s = clip.skeleton;
  const Pose pose = clip.pose(17);
  std::vector<Vec3> world(static_cast<std::size_t>(s.jointCount()));
  std::vector<Quat> worldRot(world.size());
  forwardKinematics(s, pose, world, worldRot);
  PerRole<Vec3> roles;
  canonicalRolePositions(s, world, roles);
  CHECK(roles[index(Role::kChest)] == world[static_cast<std::size_t>(s.roleJoint(Role::kChest))]);
}

namespace {
// The sample walk's joints, for rigs built from it with one thing changed.
std::vector<JointDesc> sampleJoints() {
  const Skeleton& s = makeSampleWalk().skeleton;
  std::vector<JointDesc> joints;
  for (int j = 0; j < s.jointCount(); ++j) joints.push_back(s.joint(j));
  return joints;
}
int jointNamed(const std::vector<JointDesc>& joints, const std::string& name) {
  for (std::size_t j = 0; j < joints.size(); ++j)
    if (joints[j].name == name) return static_cast<int>(j);
  FAIL("no joint " << name);
  return -1;
}
}  // namespace

TEST_CASE("Pose: validateRoleLayout wants the roles on a body: chains, limbs in place, human proportions", "[skeleton][roles][errors]") {
  const Skeleton good = Skeleton::create(sampleJoints()).value();
  REQUIRE(good.hasRoles());
  CHECK(validateRoleLayout(good).ok());
  CHECK(validateSkeleton(good).ok());
  auto layoutError = [](std::vector<JointDesc> joints) {
    auto s = Skeleton::create(std::move(joints));
    REQUIRE(s.ok());
    CHECK_FALSE(s->hasRoles());  // the roles are not adopted
    return s->roleMappingError();
  };
  {  // the left knee hangs from the pelvis, not from the left hip
    auto joints = sampleJoints();
    joints[static_cast<std::size_t>(jointNamed(joints, "LowerLeg_L"))].parent = 0;
    CHECK_THAT(layoutError(joints), Catch::Contains("roles l_hip, l_knee and l_ankle are not one chain"));
  }
  {  // an arm under the pelvis
    auto joints = sampleJoints();
    joints[static_cast<std::size_t>(jointNamed(joints, "Shoulder_R"))].parent = 0;
    CHECK_THAT(layoutError(joints), Catch::Contains("role r_shoulder does not hang from the chest"));
  }
  {  // a whole leg under the head
    auto joints = sampleJoints();
    joints[static_cast<std::size_t>(jointNamed(joints, "UpperLeg_L"))].parent = jointNamed(joints, "Head");
    auto s = Skeleton::create(std::move(joints));
    REQUIRE(s.ok());
    CHECK_THAT(s->roleMappingError(), Catch::Contains("role l_hip does not hang from the pelvis below the chest"));
  }
  {  // a 99 km spine: within the reader's 1e7 bound, not within a body
    auto joints = sampleJoints();
    joints[static_cast<std::size_t>(jointNamed(joints, "Chest"))].restOffset.y = 9.9e6;
    CHECK_THAT(layoutError(joints),
               Catch::Contains("in the rest pose chest lies") && Catch::Contains("leg lengths from the pelvis, a human's roles within 4"));
  }
  {  // a wrist a kilometre out
    auto joints = sampleJoints();
    joints[static_cast<std::size_t>(jointNamed(joints, "Hand_L"))].restOffset.x = 1e5;
    CHECK_THAT(layoutError(joints), Catch::Contains("l_wrist lies"));
  }
}
