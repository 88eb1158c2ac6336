// The expression rig: segment directions measured, and a sample applied, the same on rigs whose
// conventions differ (axes, units, bind frames, names).
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/edit/expression_rig.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/shared_data.hpp"
#include "support/test_rigs.hpp"

using namespace eemc;

TEST_CASE("Expression rig: the same pose measures the same segment directions on a rig with other conventions", "[expression][rigs][shared]") {
  const BvhClip clip = readBvhFile(test::sharedClip("dataset-1_walk_normal_001.bvh")).value();
  const Skeleton& s = clip.skeleton;
  const test::RigConversion c = test::convertRig(s, Axis::kZ, 0.0254, 5);
  const auto a = ExpressionRig<Skeleton>::create(s).value();
  const auto b = ExpressionRig<test::TestRig>::create(c.rig).value();
  const int n = s.jointCount();
  std::vector<Vec3> pa(static_cast<std::size_t>(n)), pb(pa.size());
  std::vector<Quat> ra(pa.size()), rb(pa.size());
  HeadingFrame h;
  for (int f = 0; f < clip.frameCount; f += 17) {
    Pose pose = clip.pose(f);
    const Pose rigPose = test::toRig(c, pose);
    forwardKinematics(s, pose, pa, ra);
    forwardKinematics(c.rig, rigPose, pb, rb);
    PerRole<Vec3> roles{};
    canonicalRolePositions(s, pa, roles);
    followHeadingFrame(roles, h);
    std::array<Vec3, kExpressionSegmentCount> da{}, db{};
    a.measure(pa, ra, h, da);
    b.measure(pb, rb, h, db);
    // The head's end differs (Bandai's end site; the test rig has none), every other segment matches.
    for (std::size_t k = 0; k < kExpressionSegmentCount; ++k)
      if (k != static_cast<std::size_t>(ExpressionSegment::kHead)) CHECK(glm::length(da[k] - db[k]) < 1e-9);
    // The same sample moves both the same way.
    ExpressionSample x;
    x.swing[static_cast<std::size_t>(ExpressionSegment::kUpperTrunk)] = Vec3(0.3, 0.0, 0.0);
    x.swing[static_cast<std::size_t>(ExpressionSegment::kLeftForearm)] = Vec3(0.0, 0.4, 0.2);
    x.pelvisHeight = -0.04;
    Pose rigMoved = rigPose;
    a.apply(pose.translations, pose.rotations, pa, ra, h, x, 0.8);
    b.apply(rigMoved.translations, rigMoved.rotations, pb, rb, h, x, 0.8);
    const Pose back = test::fromRig(c, rigMoved);
    std::vector<Vec3> pc(pa.size());
    std::vector<Quat> rc(pa.size());
    forwardKinematics(s, back, pc, rc);
    std::vector<Vec3> fresh(pa.size());
    forwardKinematics(s, pose, fresh, rc);
    const int neck = s.roleJoint(Role::kNeck);
    for (int j = 0; j < n; ++j) {
      bool belowNeck = false;
      for (int k = s.parent(j); k >= 0; k = s.parent(k)) belowNeck |= k == neck;
      if (belowNeck) continue;
      CHECK(glm::length(pc[static_cast<std::size_t>(j)] - fresh[static_cast<std::size_t>(j)]) < 1e-6);
      CHECK(glm::length(fresh[static_cast<std::size_t>(j)] - pa[static_cast<std::size_t>(j)]) < 1e-6);  // the world arrays kept up
    }
  }
}

// A CMU-style rig whose neck joint sits on its chest: the upper trunk's bend must still turn the chest
// (shoulders and head follow) as it does on the rig with a chest-to-neck bone.
TEST_CASE("Expression rig: a zero-length chest-to-neck bone puts the upper trunk's bend into the chest", "[expression][rigs]") {
  const BvhClip clip = makeSampleWalk();
  const Skeleton& s = clip.skeleton;
  const int neck = s.roleJoint(Role::kNeck), chest = s.roleJoint(Role::kChest);
  std::vector<JointDesc> joints;
  for (int j = 0; j < s.jointCount(); ++j) joints.push_back(s.joint(j));
  const Vec3 neckBone = joints[static_cast<std::size_t>(neck)].restOffset;
  joints[static_cast<std::size_t>(neck)].restOffset = Vec3(0.0);
  for (auto& d : joints)
    if (d.parent == neck) d.restOffset += neckBone;  // the head stays where it was
  const Skeleton flat = Skeleton::create(joints, s.canonicalFrame()).value();
  const auto usual = ExpressionRig<Skeleton>::create(s).value();
  const auto zero = ExpressionRig<Skeleton>::create(flat).value();
  REQUIRE(zero.hasSegment(ExpressionSegment::kUpperTrunk));

  const Pose pose = clip.pose(10);
  const int n = s.jointCount();
  std::vector<Vec3> pu(static_cast<std::size_t>(n)), pz(pu.size());
  std::vector<Quat> ru(pu.size()), rz(pu.size());
  forwardKinematics(s, pose, pu, ru);
  forwardKinematics(flat, pose, pz, rz);
  PerRole<Vec3> roles{};
  canonicalRolePositions(s, pu, roles);
  HeadingFrame h;
  followHeadingFrame(roles, h);
  ExpressionSample x;
  x.swing[static_cast<std::size_t>(ExpressionSegment::kUpperTrunk)] = Vec3(0.35, 0.0, 0.0);  // 20 degrees about the lateral axis
  Pose movedUsual = pose, movedZero = pose;
  const std::vector<Vec3> zeroBefore = pz;
  usual.apply(movedUsual.translations, movedUsual.rotations, pu, ru, h, x, 0.8);
  zero.apply(movedZero.translations, movedZero.rotations, pz, rz, h, x, 0.8);
  // The chest turned, not the neck; the shoulder moved about as far as on the usual rig.
  CHECK(glm::length(glm::conjugate(pose.rotations[static_cast<std::size_t>(chest)]) * movedZero.rotations[static_cast<std::size_t>(chest)] -
                    Quat(1, 0, 0, 0)) > 0.05);
  CHECK(movedZero.rotations[static_cast<std::size_t>(neck)] == pose.rotations[static_cast<std::size_t>(neck)]);
  const int shoulder = s.roleJoint(Role::kLeftShoulder);
  const double usualShift = glm::length(pu[static_cast<std::size_t>(shoulder)] - zeroBefore[static_cast<std::size_t>(shoulder)]);
  const double zeroShift = glm::length(pz[static_cast<std::size_t>(shoulder)] - zeroBefore[static_cast<std::size_t>(shoulder)]);
  CHECK(usualShift > 0.02);
  CHECK(zeroShift == Approx(usualShift).epsilon(0.35));

  // With the head's own swing as well, the head lands where the rig with a neck base puts it: its
  // turn pivots at the chest there, so it takes the trunk's swing for the neck's share.
  x.swing[static_cast<std::size_t>(ExpressionSegment::kHead)] = Vec3(0.6, 0.0, 0.0);
  forwardKinematics(s, pose, pu, ru);
  forwardKinematics(flat, pose, pz, rz);
  movedUsual = pose;
  movedZero = pose;
  usual.apply(movedUsual.translations, movedUsual.rotations, pu, ru, h, x, 0.8);
  zero.apply(movedZero.translations, movedZero.rotations, pz, rz, h, x, 0.8);
  int head = neck;
  for (int j = 0; j < n; ++j)
    if (s.parent(j) == neck) head = j;
  const auto hd = static_cast<std::size_t>(head);
  const double headMoved = glm::length(pu[hd] - zeroBefore[hd]);
  CHECK(headMoved > 0.05);
  CHECK(glm::length(pz[hd] - pu[hd]) < 0.015);
}
