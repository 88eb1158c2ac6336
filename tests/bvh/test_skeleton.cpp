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
#include <eemc/core/right_handed_view.hpp>
#include <eemc/core/skeleton_traits.hpp>
#include <eemc/ik/body_ik_solver.hpp>
#include <eemc/offline/role_track.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/engine_rig.hpp"

using namespace eemc;

using eemc::test::EngineRig;
using eemc::test::makeEngineRig;

namespace {

// The engine rig with its bone labels offered as joint names, and a turned bind frame for bone 3.
struct NamedRig {
  EngineRig rig = makeEngineRig();
  Quat neckRest = Quat(1, 0, 0, 0);
};

}  // namespace

template <>
struct eemc::SkeletonTraits<NamedRig> {
  using Base = SkeletonTraits<EngineRig>;
  static int jointCount(const NamedRig& r) { return Base::jointCount(r.rig); }
  static int parent(const NamedRig& r, int j) { return Base::parent(r.rig, j); }
  static Vec3 restOffset(const NamedRig& r, int j) { return Base::restOffset(r.rig, j); }
  static Quat restRotation(const NamedRig& r, int j) { return j == 3 ? r.neckRest : Quat(1, 0, 0, 0); }
  static int roleJoint(const NamedRig& r, Role role) { return Base::roleJoint(r.rig, role); }
  static Axis upAxis(const NamedRig&) { return Axis::kZ; }
  static double metresPerUnit(const NamedRig&) { return 1.0; }
  static const char* jointName(const NamedRig& r, int j) { return r.rig.bones[j].label; }
};

static_assert(HumanoidSkeleton<Skeleton>);
static_assert(HumanoidSkeleton<EngineRig>);
static_assert(HumanoidSkeleton<NamedRig>);
static_assert(!HumanoidSkeleton<int>);
static_assert(NamesJoints<Skeleton> && NamesJoints<NamedRig> && !NamesJoints<EngineRig>);
static_assert(NamesJoints<RightHandedView<NamedRig>> && !NamesJoints<RightHandedView<EngineRig>>);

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
  CHECK_THAT(validateSkeleton(swapped).error().message, Catch::Contains("joint 5 has parent joint 6, which is listed after it"));
  CHECK_THAT(BodyIkSolver<EngineRig>::create(swapped).error().message, Catch::Contains("joint 5 has parent joint 6"));
  EngineRig twoRoots = rig;
  twoRoots.bones[7].parentBone = -1;
  CHECK_THAT(validateSkeleton(twoRoots).error().message, Catch::Contains("joint 7 is a second root"));
  EngineRig outside = rig;
  outside.bones[3].parentBone = -5;
  CHECK_THAT(validateSkeleton(outside).error().message, Catch::Contains("joint 3 has parent -5, which is not a joint"));
  EngineRig beyond = rig;
  beyond.bones[3].parentBone = 99;
  CHECK_THAT(validateSkeleton(beyond).error().message, Catch::Contains("joint 3 has parent 99, which is not a joint"));
  EngineRig notRoot = rig;
  notRoot.bones[0].parentBone = 2;
  CHECK_THAT(validateSkeleton(notRoot).error().message, Catch::Contains("joint 0 must be the root (parent -1), has parent 2"));
  // Without names, a joint is found by its index and its parent's.
  EngineRig inf = rig;
  inf.bones[2].bind[1] = std::numeric_limits<float>::infinity();
  CHECK_THAT(validateSkeleton(inf).error().message, Catch::Contains("joint 2 (child of joint 1) has a non-finite rest offset"));
}

TEST_CASE("Skeleton validation: a rig whose traits name joints gets errors that name them", "[skeleton][errors]") {
  const NamedRig rig;
  REQUIRE(validateSkeleton(rig).ok());
  NamedRig swapped = rig;
  std::swap(swapped.rig.bones[5], swapped.rig.bones[6]);
  swapped.rig.bones[5].parentBone = 6;
  swapped.rig.bones[6].parentBone = 4;
  const std::string order = "joint 5 'foot_l' has parent joint 6 'calf_l', which is listed after it; list every parent before its children";
  CHECK_THAT(validateSkeleton(swapped).error().message, Catch::Contains(order));
  CHECK_THAT(BodyIkSolver<NamedRig>::create(swapped).error().message, Catch::Contains(order));
  NamedRig twoRoots = rig;
  twoRoots.rig.bones[7].parentBone = -1;
  CHECK_THAT(validateSkeleton(twoRoots).error().message, Catch::Contains("joint 7 'thigh_r' is a second root"));
  NamedRig inf = rig;
  inf.rig.bones[2].bind[1] = std::numeric_limits<float>::infinity();
  CHECK_THAT(validateSkeleton(inf).error().message, Catch::Contains("joint 2 'spine_03' has a non-finite rest offset"));
  NamedRig unnormalised = rig;
  unnormalised.neckRest = Quat(2, 0, 0, 0);
  CHECK_THAT(validateSkeleton(unnormalised).error().message, Catch::Contains("joint 3 'neck_01' has a rest rotation of norm 2"));
  // Seen right-handed (as the controller sees a left-handed rig), the rig keeps its names.
  const RightHandedView<NamedRig> view(inf);
  CHECK_THAT(validateSkeleton(view).error().message, Catch::Contains("joint 2 'spine_03' has a non-finite rest offset"));
  // A name from a file cannot send control bytes to a terminal.
  NamedRig hostile = inf;
  hostile.rig.bones[2].label = "spine\x1b[31m";
  CHECK_THAT(validateSkeleton(hostile).error().message, Catch::Contains("joint 2 'spine\\x1b[31m'"));
}
