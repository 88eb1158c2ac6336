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

namespace {

// Three joints in a line, the middle one's bind frame turned: what the traits' conventions say.
struct TurnedChain {
  Quat middleRest = axisAngle({0, 0, 1}, kPi / 2);  // a quarter turn about the rig's up (Z)
};

}  // namespace

template <>
struct eemc::SkeletonTraits<TurnedChain> {
  static int jointCount(const TurnedChain&) { return 3; }
  static int parent(const TurnedChain&, int j) { return j - 1; }
  static Vec3 restOffset(const TurnedChain&, int j) { return j == 0 ? Vec3(0, 0, 1) : Vec3(1, 0, 0); }
  static Quat restRotation(const TurnedChain& c, int j) { return j == 1 ? c.middleRest : Quat(1, 0, 0, 0); }
  static int roleJoint(const TurnedChain&, Role) { return 0; }
  static Axis upAxis(const TurnedChain&) { return Axis::kZ; }
  static double metresPerUnit(const TurnedChain&) { return 1.0; }
};

TEST_CASE("Skeleton traits: a Quat is (w, x, y, z); a rest offset is in the parent's bind frame", "[skeleton][concept]") {
  // glm's constructor takes w first, the order the docs give (engines write (x, y, z, w)).
  const Quat q(0.5, 0.1, 0.2, 0.3);
  CHECK(q.w == 0.5);
  CHECK(q.x == 0.1);
  CHECK(q.y == 0.2);
  CHECK(q.z == 0.3);
  const double h = std::sqrt(0.5);
  const Quat quarter = axisAngle({0, 0, 1}, kPi / 2);
  CHECK(quarter.w == Approx(h));
  CHECK(quarter.z == Approx(h));
  CHECK(std::abs(quarter.x) + std::abs(quarter.y) < 1e-15);

  // The last joint's offset (1, 0, 0) is turned by its parent's bind rotation: it lands along +Y, one
  // unit from the middle joint, which itself sits along +X of the unturned root.
  const TurnedChain chain;
  std::vector<Vec3> wp(3);
  std::vector<Quat> wr(3);
  forwardKinematics(chain, restPose(chain), wp, wr);
  CHECK(glm::length(wp[1] - Vec3(1, 0, 1)) < 1e-12);
  CHECK(glm::length(wp[2] - Vec3(1, 1, 1)) < 1e-12);
  // A pose's translations are in the same frame: the same offset posed, the middle joint turned back.
  Pose posed = restPose(chain);
  posed.rotations[1] = Quat(1, 0, 0, 0);
  forwardKinematics(chain, posed, wp, wr);
  CHECK(glm::length(wp[2] - Vec3(2, 0, 1)) < 1e-12);
}
