#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/body_ik_solver.hpp>
#include <eemc/heading_frame.hpp>
#include <eemc/pose.hpp>
#include <eemc/role_track.hpp>
#include <eemc/sample_motion.hpp>
#include <eemc/skeleton.hpp>
#include <eemc/skeleton_traits.hpp>

using namespace eemc;

namespace {

// An engine-like skeleton: its own storage, names and conventions (Z up, metres, arrays of
// floats), adapted to EEMC through SkeletonTraits only, with no EEMC types inside.
struct EngineRig {
  struct Bone {
    const char* label;
    int parentBone;
    float bind[3];
  };
  std::vector<Bone> bones;
  std::array<int, kRoleCount> roleBones{};
};

EngineRig makeEngineRig() {
  // Z up, facing +Y, left = -X... the rig's own choice: right-handed, facing +Y, so right is +X.
  EngineRig rig;
  rig.bones = {
      {"root_pelvis", -1, {0, 0, 0.95f}},  {"spine_01", 0, {0, 0, 0.12f}}, {"spine_03", 1, {0, 0, 0.25f}},
      {"neck_01", 2, {0, 0, 0.2f}},        {"thigh_l", 0, {-0.1f, 0, -0.05f}}, {"calf_l", 4, {0, 0, -0.44f}},
      {"foot_l", 5, {0, 0, -0.42f}},       {"thigh_r", 0, {0.1f, 0, -0.05f}}, {"calf_r", 7, {0, 0, -0.44f}},
      {"foot_r", 8, {0, 0, -0.42f}},       {"upperarm_l", 2, {-0.18f, 0, 0.18f}}, {"lowerarm_l", 10, {0, 0, -0.28f}},
      {"hand_l", 11, {0, 0, -0.25f}},      {"upperarm_r", 2, {0.18f, 0, 0.18f}}, {"lowerarm_r", 13, {0, 0, -0.28f}},
      {"hand_r", 14, {0, 0, -0.25f}},
  };
  // pelvis, chest, neck, l/r hip, l/r knee, l/r ankle, l/r shoulder, l/r elbow, l/r wrist
  rig.roleBones = {0, 2, 3, 4, 7, 5, 8, 6, 9, 10, 13, 11, 14, 12, 15};
  return rig;
}

}  // namespace

template <>
struct eemc::SkeletonTraits<EngineRig> {
  static int jointCount(const EngineRig& r) { return static_cast<int>(r.bones.size()); }
  static int parent(const EngineRig& r, int j) { return r.bones[j].parentBone; }
  static Vec3 restOffset(const EngineRig& r, int j) { return {r.bones[j].bind[0], r.bones[j].bind[1], r.bones[j].bind[2]}; }
  static int roleJoint(const EngineRig& r, Role role) { return r.roleBones[index(role)]; }
  static Axis upAxis(const EngineRig&) { return Axis::kZ; }
  static double metresPerUnit(const EngineRig&) { return 1.0; }
};

static_assert(HumanoidSkeleton<Skeleton>);
static_assert(HumanoidSkeleton<EngineRig>);
static_assert(!HumanoidSkeleton<int>);

TEST_CASE("Skeleton: validation rejects bad hierarchies with a named joint", "[skeleton][errors]") {
  auto joint = [](std::string name, int parent) { JointDesc d; d.name = std::move(name); d.parent = parent; return d; };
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

TEST_CASE("Skeleton: roles map automatically for Bandai, CMU and Mixamo names", "[skeleton][roles]") {
  const std::vector<std::string> cmu = {"Hips", "LHipJoint", "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg", "RightFoot",
                                        "LowerBack", "Spine", "Spine1", "Neck", "Neck1", "Head", "LeftShoulder", "LeftArm",
                                        "LeftForeArm", "LeftHand", "RightShoulder", "RightArm", "RightForeArm", "RightHand"};
  auto m = mapRolesAutomatically(cmu);
  REQUIRE(m.ok());
  CHECK(m->convention == "cmu");
  CHECK(cmu[m->joints[index(Role::kChest)]] == "Spine1");

  const std::vector<std::string> mixamo = {"mixamorig:Hips", "mixamorig:Spine", "mixamorig:Spine1", "mixamorig:Spine2", "mixamorig:Neck",
                                           "mixamorig:LeftUpLeg", "mixamorig:LeftLeg", "mixamorig:LeftFoot", "mixamorig:RightUpLeg",
                                           "mixamorig:RightLeg", "mixamorig:RightFoot", "mixamorig:LeftArm", "mixamorig:LeftForeArm",
                                           "mixamorig:LeftHand", "mixamorig:RightArm", "mixamorig:RightForeArm", "mixamorig:RightHand"};
  auto mx = mapRolesAutomatically(mixamo);
  REQUIRE(mx.ok());
  CHECK(mx->convention == "mixamo");
  CHECK(mixamo[mx->joints[index(Role::kChest)]] == "mixamorig:Spine2");

  const BvhClip sample = makeSampleWalk();
  CHECK(sample.skeleton.roleConvention() == "bandai-namco");
}

TEST_CASE("Skeleton: missing roles are listed; an explicit map fixes them", "[skeleton][roles][errors]") {
  const std::vector<std::string> names = {"pelvis_bone", "Chest", "Neck", "UpperLeg_L", "UpperLeg_R", "LowerLeg_L", "LowerLeg_R",
                                          "Foot_L", "Foot_R", "UpperArm_L", "UpperArm_R", "LowerArm_L", "LowerArm_R", "wristL", "wristR"};
  auto m = mapRolesAutomatically(names);
  REQUIRE_FALSE(m.ok());
  CHECK_THAT(m.error().message, Catch::Contains("roles not found: pelvis, l_wrist, r_wrist"));
  // A rig without legs names exactly the six leg roles, not all fifteen.
  const std::vector<std::string> noLegs = {"Hips", "Spine", "Chest", "Neck", "Head", "Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L",
                                           "Shoulder_R", "UpperArm_R", "LowerArm_R", "Hand_R"};
  auto legless = mapRolesAutomatically(noLegs);
  REQUIRE_FALSE(legless.ok());
  CHECK_THAT(legless.error().message, Catch::EndsWith("roles not found: l_hip, r_hip, l_knee, r_knee, l_ankle, r_ankle"));

  std::vector<std::pair<std::string, std::string>> explicitMap;
  for (std::size_t r = 0; r < kRoleCount; ++r) explicitMap.emplace_back(std::string(kRoleNames[r]), names[r]);
  auto e = mapRolesExplicitly(names, explicitMap);
  REQUIRE(e.ok());
  CHECK(e->joints[index(Role::kLeftWrist)] == 13);

  explicitMap[0].second = "nope";
  CHECK_THAT(mapRolesExplicitly(names, explicitMap).error().message, Catch::Contains("role 'pelvis' names joint 'nope'"));
  explicitMap[0] = {"tail", "pelvis_bone"};
  CHECK_THAT(mapRolesExplicitly(names, explicitMap).error().message, Catch::Contains("unknown role 'tail'"));
  explicitMap.erase(explicitMap.begin());
  CHECK_THAT(mapRolesExplicitly(names, explicitMap).error().message, Catch::Contains("roles not found: pelvis"));
}

TEST_CASE("Heading frame: forward x up = right, independent of walking direction", "[skeleton][heading]") {
  for (double yaw : {0.0, 0.7, 2.0, -2.9}) {
    const Quat q = axisAngle({0, 1, 0}, yaw);
    const Vec3 pelvis(1, 0.9, -2);
    HeadingFrame f;
    REQUIRE(computeHeadingFrame(pelvis, pelvis + q * Vec3(0.1, -0.05, 0.0), pelvis + q * Vec3(-0.1, -0.05, 0.0), f));
    CHECK(glm::length(glm::cross(f.forward, f.up) - f.right) < 1e-12);
    // Facing +Z in the character's own frame: forward is the yawed +Z, right the yawed -X.
    CHECK(glm::length(f.forward - q * Vec3(0, 0, 1)) < 1e-12);
    const Vec3 local = f.toLocal(pelvis + q * Vec3(-0.3, 0.2, 0.5));
    CHECK(local.x == Approx(0.3));
    CHECK(local.y == Approx(0.2));
    CHECK(local.z == Approx(0.5));
    CHECK(glm::length(f.toWorld(local) - (pelvis + q * Vec3(-0.3, 0.2, 0.5))) < 1e-12);
  }
  HeadingFrame prev, f;
  prev.right = {0, 0, 1};
  prev.forward = {-1, 0, 0};
  CHECK_FALSE(computeHeadingFrame({0, 1, 0}, {0, 0.9, 0}, {0, 0.8, 0}, f, &prev));
  CHECK(f.right == prev.right);
}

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

TEST_CASE("Pose: validation names non-finite joints and size mismatches", "[skeleton][errors]") {
  const BvhClip clip = makeSampleWalk();
  Pose p = clip.pose(0);
  CHECK(validatePose(clip.skeleton, p.translations, p.rotations).ok());
  p.rotations[3].x = std::nan("");
  CHECK_THAT(validatePose(clip.skeleton, p.translations, p.rotations).error().message, Catch::Contains("joint 3 rotation"));
  p.rotations[3] = Quat(0, 0, 0, 0);
  CHECK_THAT(validatePose(clip.skeleton, p.translations, p.rotations).error().message, Catch::Contains("joint 3 rotation is not a unit quaternion (norm 0"));
  p.rotations[3] = Quat(1, 0, 0, 0);
  p.translations[2].y = -2e7;
  CHECK_THAT(validatePose(clip.skeleton, p.translations, p.rotations).error().message, Catch::Contains("joint 2 translation is beyond 1e7"));
  p.rotations.pop_back();
  CHECK_THAT(validatePose(clip.skeleton, p.translations, p.rotations).error().message, Catch::Contains("skeleton has 21 joints"));
}

TEST_CASE("Body scale: a zero and an overflowing leg are told apart", "[skeleton][errors]") {
  const BvhClip clip = makeSampleWalk();
  std::vector<JointDesc> joints;
  for (int j = 0; j < clip.skeleton.jointCount(); ++j) joints.push_back(clip.skeleton.joint(j));
  double L = 0.0;
  REQUIRE(checkBodyScale(clip.skeleton, L).ok());
  auto withLegBones = [&](double length) {  // thighs and shins
    std::vector<JointDesc> changed = joints;
    for (auto& j : changed)
      if (j.name == "LowerLeg_L" || j.name == "LowerLeg_R" || j.name == "Foot_L" || j.name == "Foot_R") j.restOffset = Vec3(0.0, -length, 0.0);
    return Skeleton::create(changed).value();
  };
  CHECK_THAT(checkBodyScale(withLegBones(0.0), L).error().message, Catch::Contains("is zero"));
  CHECK_THAT(checkBodyScale(withLegBones(1e308), L).error().message, Catch::Contains("is not finite"));
}

TEST_CASE("Canonical frame: conversions are proper rotations and invert", "[skeleton]") {
  for (Axis up : {Axis::kX, Axis::kY, Axis::kZ}) {
    const CanonicalFrame f{up, 0.01};
    const Vec3 p(3, -4, 5);
    CHECK(glm::length(f.fromCanonical(f.toCanonical(p)) - p) < 1e-12);
    CHECK(glm::length(f.toCanonical(axisVector(up)) - Vec3(0, 0.01, 0)) < 1e-15);
    CHECK(glm::length(f.rotationToCanonical() * p * 0.01 - f.toCanonical(p)) < 1e-12);
  }
}

TEST_CASE("Rotation vectors: the series quaternion matches angle-axis, up to a quarter turn and beyond", "[skeleton]") {
  const Vec3 axis = glm::normalize(Vec3(0.3, -0.8, 0.52));
  for (double angle : {0.0, 1e-12, 1e-6, 0.01, 0.3, 0.7, kPi / 4, kPi / 4 + 1e-9, 1.0, 2.5, kPi}) {
    const Quat expected = axisAngle(axis, angle);
    const Quat q = quatFromRotationVector(angle * axis);
    INFO("angle " << angle);
    const double tolerance = angle <= kPi / 4 ? 2e-16 : 1e-15;  // beyond: angle-axis of the vector's rounded length
    CHECK(std::abs(q.w - expected.w) < tolerance);
    CHECK(glm::length(Vec3(q.x, q.y, q.z) - Vec3(expected.x, expected.y, expected.z)) < tolerance);
    CHECK(std::abs(glm::length(glm::dvec4(q.w, q.x, q.y, q.z)) - 1.0) < 3e-16);
  }
}
