#pragma once
// An engine-like skeleton: its own storage, names and conventions (Z up, metres, arrays of floats),
// adapted to EEMC through SkeletonTraits only, with no EEMC types inside.
#include <array>
#include <vector>

#include <eemc/core/skeleton_traits.hpp>

namespace eemc::test {

struct EngineRig {
  struct Bone {
    const char* label;
    int parentBone;
    float bind[3];
  };
  std::vector<Bone> bones;
  std::array<int, kRoleCount> roleBones{};
};

inline EngineRig makeEngineRig() {
  // Z up, facing +Y, left = -X... the rig's own choice: right-handed, facing +Y, so right is +X.
  EngineRig rig;
  rig.bones = {
      {"root_pelvis", -1, {0, 0, 0.95f}}, {"spine_01", 0, {0, 0, 0.12f}},        {"spine_03", 1, {0, 0, 0.25f}},
      {"neck_01", 2, {0, 0, 0.2f}},       {"thigh_l", 0, {-0.1f, 0, -0.05f}},    {"calf_l", 4, {0, 0, -0.44f}},
      {"foot_l", 5, {0, 0, -0.42f}},      {"thigh_r", 0, {0.1f, 0, -0.05f}},     {"calf_r", 7, {0, 0, -0.44f}},
      {"foot_r", 8, {0, 0, -0.42f}},      {"upperarm_l", 2, {-0.18f, 0, 0.18f}}, {"lowerarm_l", 10, {0, 0, -0.28f}},
      {"hand_l", 11, {0, 0, -0.25f}},     {"upperarm_r", 2, {0.18f, 0, 0.18f}},  {"lowerarm_r", 13, {0, 0, -0.28f}},
      {"hand_r", 14, {0, 0, -0.25f}},
  };
  // pelvis, chest, neck, l/r hip, l/r knee, l/r ankle, l/r shoulder, l/r elbow, l/r wrist
  rig.roleBones = {0, 2, 3, 4, 7, 5, 8, 6, 9, 10, 13, 11, 14, 12, 15};
  return rig;
}

}  // namespace eemc::test

template <>
struct eemc::SkeletonTraits<eemc::test::EngineRig> {
  using EngineRig = eemc::test::EngineRig;
  static int jointCount(const EngineRig& r) { return static_cast<int>(r.bones.size()); }
  static int parent(const EngineRig& r, int j) { return r.bones[j].parentBone; }
  static Vec3 restOffset(const EngineRig& r, int j) { return {r.bones[j].bind[0], r.bones[j].bind[1], r.bones[j].bind[2]}; }
  static int roleJoint(const EngineRig& r, Role role) { return r.roleBones[index(role)]; }
  static Axis upAxis(const EngineRig&) { return Axis::kZ; }
  static double metresPerUnit(const EngineRig&) { return 1.0; }
};
