// SkeletonTraits: an engine's own skeleton type plugged in, with its own storage and axes.
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/core/heading_frame.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/core/skeleton_traits.hpp>

#include "support/engine_rig.hpp"

using namespace eemc;
using eemc::test::EngineRig;
using eemc::test::makeEngineRig;

TEST_CASE("Skeleton concept: an engine rig (Z up, own storage) runs FK and role lookup", "[skeleton][concept]") {
  const EngineRig rig = makeEngineRig();
  REQUIRE(validateRoles(rig).ok());
  const int n = SkeletonTraits<EngineRig>::jointCount(rig);
  Pose pose = restPose(rig);
  // Bend the left knee 90° about the rig's lateral axis (X): the foot swings along the rig's Y.
  pose.rotations[5] = axisAngle({1, 0, 0}, kPi / 2);
  std::vector<Vec3> wp(n);
  std::vector<Quat> wr(n);
  forwardKinematics(rig, pose, wp, wr);
  CHECK(wp[6].x == Approx(-0.1f));
  CHECK(wp[6].z == Approx(0.95 - 0.05 - 0.44).epsilon(1e-6));
  CHECK(std::abs(wp[6].y) == Approx(0.42).epsilon(1e-6));

  PerRole<Vec3> roles{};
  canonicalRolePositions(rig, wp, roles);
  // Canonical is Y up: the rig's Z height becomes Y.
  CHECK(roles[index(Role::kPelvis)].y == Approx(0.95));
  CHECK(roles[index(Role::kNeck)].y == Approx(0.95 + 0.12 + 0.25 + 0.2).epsilon(1e-6));
  CHECK(bodyScaleOf(rig) == Approx(0.86).epsilon(1e-6));
  // The heading frame of the canonical roles puts the rig's right (+X) on the right axis.
  const HeadingFrame hf = headingFrameOf(roles);
  CHECK(hf.right.x == Approx(1.0));

  EngineRig broken = rig;
  broken.roleBones[index(Role::kNeck)] = -1;
  broken.roleBones[index(Role::kLeftAnkle)] = 99;
  CHECK_THAT(validateRoles(broken).error().message, Catch::Contains("roles not found: neck, l_ankle"));
}
