#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/bvh/skeleton.hpp>
#include <eemc/core/heading_frame.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/core/skeleton_traits.hpp>
#include <eemc/ik/body_ik_solver.hpp>
#include <eemc/offline/role_track.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/engine_rig.hpp"

using namespace eemc;

using eemc::test::EngineRig;
using eemc::test::makeEngineRig;

static_assert(HumanoidSkeleton<Skeleton>);
static_assert(HumanoidSkeleton<EngineRig>);
static_assert(!HumanoidSkeleton<int>);

TEST_CASE("Skeleton: an explicit role map whose roles are not on a body is refused, the old map kept", "[skeleton][roles][errors]") {
  Skeleton s = makeSampleWalk().skeleton;
  REQUIRE(s.hasRoles());
  const RoleMap before = s.roleMap();
  std::vector<std::pair<std::string, std::string>> map;
  for (std::size_t r = 0; r < kRoleCount; ++r) map.emplace_back(std::string(kRoleNames[r]), s.jointName(s.roleJoint(static_cast<Role>(r))));
  std::swap(map[index(Role::kLeftKnee)].second, map[index(Role::kLeftAnkle)].second);  // the ankle above the knee
  const Status st = s.setRoleMap(map);
  REQUIRE_FALSE(st.ok());
  CHECK_THAT(st.error().message, Catch::Contains("roles l_hip, l_knee and l_ankle are not one chain"));
  CHECK(s.hasRoles());
  CHECK(s.roleMap() == before);
  std::swap(map[index(Role::kLeftKnee)].second, map[index(Role::kLeftAnkle)].second);
  CHECK(s.setRoleMap(map).ok());
  CHECK(s.roleConvention() == "explicit");
}

TEST_CASE("Skeleton: validation rejects bad hierarchies with a named joint", "[skeleton][errors]") {
  auto joint = [](std::string name, int parent) {
    JointDesc d;
    d.name = std::move(name);
    d.parent = parent;
    return d;
  };
  CHECK_THAT(Skeleton::create({}).error().message, Catch::Contains("no joints"));
  CHECK_THAT(Skeleton::create({joint("a", -1), joint("a", 0)}).error().message, Catch::Contains("duplicate joint name 'a'"));
  CHECK_THAT(Skeleton::create({joint("a", -1), joint("b", 1)}).error().message, Catch::Contains("joint 1 'b': parent 1"));
  CHECK_THAT(Skeleton::create({joint("a", 0)}).error().message, Catch::Contains("must be the root"));
  CHECK_THAT(Skeleton::create({joint("", -1)}).error().message, Catch::Contains("empty name"));
  auto nanOffset = joint("a", -1);
  nanOffset.restOffset.x = std::nan("");
  CHECK_THAT(Skeleton::create({nanOffset}).error().message, Catch::Contains("not finite"));
  auto twice = joint("a", -1);
  twice.channels = {Channel::kXrotation, Channel::kXrotation};
  CHECK_THAT(Skeleton::create({twice}).error().message, Catch::Contains("listed twice"));
  CHECK_THAT(Skeleton::create({joint("a", -1)}, CanonicalFrame{Axis::kY, 0.0}).error().message, Catch::Contains("metres per unit"));
}

TEST_CASE("Skeleton validation: children before parents, second roots, bad offsets and units are refused", "[skeleton][errors]") {
  const EngineRig rig = makeEngineRig();
  REQUIRE(validateSkeleton(rig).ok());
  // Swap calf_l (5) and foot_l (6): the foot now comes first and names a parent listed after it.
  EngineRig swapped = rig;
  std::swap(swapped.bones[5], swapped.bones[6]);
  swapped.bones[5].parentBone = 6;
  swapped.bones[6].parentBone = 4;
  std::swap(swapped.roleBones[index(Role::kLeftKnee)], swapped.roleBones[index(Role::kLeftAnkle)]);
  CHECK_THAT(validateSkeleton(swapped).error().message, Catch::Contains("joint 5 has parent 6, which is listed after it"));
  CHECK_THAT(BodyIkSolver<EngineRig>::create(swapped).error().message, Catch::Contains("joint 5 has parent 6"));
  EngineRig twoRoots = rig;
  twoRoots.bones[7].parentBone = -1;
  CHECK_THAT(validateSkeleton(twoRoots).error().message, Catch::Contains("joint 7 is a second root"));
  EngineRig outside = rig;
  outside.bones[3].parentBone = -5;
  CHECK_THAT(validateSkeleton(outside).error().message, Catch::Contains("joint 3 has parent -5, which is not a joint"));
  EngineRig inf = rig;
  inf.bones[2].bind[1] = std::numeric_limits<float>::infinity();
  CHECK_THAT(validateSkeleton(inf).error().message, Catch::Contains("joint 2 has a non-finite rest offset"));
}
