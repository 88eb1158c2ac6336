#pragma once
// examples/engine_loop: the "engine's" own skeleton type (Z up, metres, float storage, its own bone
// names), its own float transforms with (x, y, z, w) quaternions, its procedural walk, and how EEMC
// sees them (eemc::SkeletonTraits): the controller reads and writes the engine's transforms directly. Code that runs controllers
// includes only <eemc/emotion_controller.hpp>, and the extern template below keeps the controller's
// body out of every file but controllers.cpp, which compiles it once.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <eemc/emotion_controller.hpp>

namespace game {

struct Bone {
  std::string name;
  int parent;
  float bind[3];  // metres, Z up, the character faces +Y
};

// One bone's local transform, as the engine keeps it.
struct Transform {
  float rotation[4] = {0, 0, 0, 1};  // x y z w
  float translation[3] = {0, 0, 0};
  float scale[3] = {1, 1, 1};  // the engine's: EEMC leaves it alone
};

struct Rig {
  std::vector<Bone> bones;
  std::array<int, eemc::kRoleCount> roleBone{};
  int find(const char* n) const {
    for (std::size_t i = 0; i < bones.size(); ++i)
      if (bones[i].name == n) return static_cast<int>(i);
    return -1;
  }
};

inline Rig makeRig() {
  Rig r;
  r.bones = {{"root_pelvis", -1, {0, 0, 0.95f}}, {"spine_01", 0, {0, 0, 0.12f}}, {"spine_03", 1, {0, 0, 0.25f}},
             {"neck_01", 2, {0, 0, 0.2f}},       {"head", 3, {0, 0, 0.1f}},      {"thigh_l", 0, {-0.1f, 0, -0.05f}},
             {"calf_l", 5, {0, 0, -0.44f}},      {"foot_l", 6, {0, 0, -0.42f}},  {"thigh_r", 0, {0.1f, 0, -0.05f}},
             {"calf_r", 8, {0, 0, -0.44f}},      {"foot_r", 9, {0, 0, -0.42f}},  {"upperarm_l", 2, {-0.18f, 0, 0.18f}},
             {"lowerarm_l", 11, {0, 0, -0.28f}}, {"hand_l", 12, {0, 0, -0.25f}}, {"upperarm_r", 2, {0.18f, 0, 0.18f}},
             {"lowerarm_r", 14, {0, 0, -0.28f}}, {"hand_r", 15, {0, 0, -0.25f}}};
  const char* roles[eemc::kRoleCount] = {"root_pelvis", "spine_03",   "neck_01",    "thigh_l",    "thigh_r",    "calf_l", "calf_r", "foot_l",
                                         "foot_r",      "upperarm_l", "upperarm_r", "lowerarm_l", "lowerarm_r", "hand_l", "hand_r"};
  for (std::size_t i = 0; i < eemc::kRoleCount; ++i) r.roleBone[i] = r.find(roles[i]);
  return r;
}

// The engine's own animation: a walk cycle along +Y, as local transforms.
inline void animate(const Rig& rig, double t, double phaseOffset, std::vector<Transform>& pose) {
  const double ph = 2.0 * eemc::kPi * t / 1.1 + phaseOffset;
  for (std::size_t b = 0; b < rig.bones.size(); ++b) {
    pose[b] = Transform{};
    for (int i = 0; i < 3; ++i) pose[b].translation[i] = rig.bones[b].bind[i];
  }
  pose[0].translation[0] = static_cast<float>(0.02 * std::sin(ph));
  pose[0].translation[1] = static_cast<float>(1.25 * t);
  pose[0].translation[2] = static_cast<float>(0.95 + 0.015 * std::cos(2 * ph));
  auto aboutX = [&](const char* bone, double rad) {
    Transform& x = pose[rig.find(bone)];
    x.rotation[0] = static_cast<float>(std::sin(0.5 * rad));
    x.rotation[3] = static_cast<float>(std::cos(0.5 * rad));
  };
  for (int side = 0; side < 2; ++side) {
    const double p = ph + side * eemc::kPi;
    aboutX(side ? "thigh_r" : "thigh_l", 0.42 * std::sin(p));                                         // + swings forward
    aboutX(side ? "calf_r" : "calf_l", -0.1 - 0.8 * std::pow(std::max(0.0, std::cos(p - 0.35)), 2));  // flex back
    aboutX(side ? "upperarm_r" : "upperarm_l", -0.3 * std::sin(p));
    aboutX(side ? "lowerarm_r" : "lowerarm_l", 0.25);
  }
}

}  // namespace game

template <>
struct eemc::SkeletonTraits<game::Rig> {
  static int jointCount(const game::Rig& r) { return static_cast<int>(r.bones.size()); }
  static int parent(const game::Rig& r, int j) { return r.bones[j].parent; }
  static Vec3 restOffset(const game::Rig& r, int j) { return {r.bones[j].bind[0], r.bones[j].bind[1], r.bones[j].bind[2]}; }
  static int roleJoint(const game::Rig& r, Role role) { return r.roleBone[eemc::index(role)]; }
  static Axis upAxis(const game::Rig&) { return Axis::kZ; }
  static double metresPerUnit(const game::Rig&) { return 1.0; }
  // The engine's transforms, read and written in the controller's own pass: no copy on the game's side.
  using LocalTransform = game::Transform;
  static Vec3 localTranslation(const game::Transform& t) { return {t.translation[0], t.translation[1], t.translation[2]}; }
  static Quat localRotation(const game::Transform& t) { return Quat(t.rotation[3], t.rotation[0], t.rotation[1], t.rotation[2]); }
  static void setLocal(game::Transform& t, const Vec3& p, const Quat& q) {
    t.translation[0] = static_cast<float>(p.x), t.translation[1] = static_cast<float>(p.y), t.translation[2] = static_cast<float>(p.z);
    t.rotation[0] = static_cast<float>(q.x), t.rotation[1] = static_cast<float>(q.y), t.rotation[2] = static_cast<float>(q.z);
    t.rotation[3] = static_cast<float>(q.w);
  }
};

extern template class eemc::EmotionController<game::Rig>;
