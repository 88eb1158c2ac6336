// The expression rig: segment directions measured, and a sample applied, the same on rigs whose
// conventions differ (axes, units, bind frames, names).
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/edit/expression_rig.hpp>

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
