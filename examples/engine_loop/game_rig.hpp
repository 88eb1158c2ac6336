#pragma once
// examples/engine_loop: the "engine's" own skeleton type (Z up, metres, float storage, its own bone
// names), its procedural walk, and how EEMC sees it (eemc::SkeletonTraits). Code that runs controllers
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

// The engine's own animation: a walk cycle along +Y, as local rotations and translations.
inline void animate(const Rig& rig, double t, double phaseOffset, std::vector<eemc::Vec3>& trans, std::vector<eemc::Quat>& rot) {
  const double ph = 2.0 * eemc::kPi * t / 1.1 + phaseOffset;
  for (std::size_t b = 0; b < rig.bones.size(); ++b) {
    trans[b] = {rig.bones[b].bind[0], rig.bones[b].bind[1], rig.bones[b].bind[2]};
    rot[b] = eemc::Quat(1, 0, 0, 0);
  }
  trans[0] = {0.02 * std::sin(ph), 1.25 * t, 0.95 + 0.015 * std::cos(2 * ph)};
  auto aboutX = [](double rad) { return eemc::axisAngle({1, 0, 0}, rad); };
  for (int side = 0; side < 2; ++side) {
    const double p = ph + side * eemc::kPi;
    rot[rig.find(side ? "thigh_r" : "thigh_l")] = aboutX(0.42 * std::sin(p));                                         // + swings forward
    rot[rig.find(side ? "calf_r" : "calf_l")] = aboutX(-0.1 - 0.8 * std::pow(std::max(0.0, std::cos(p - 0.35)), 2));  // flex back
    rot[rig.find(side ? "upperarm_r" : "upperarm_l")] = aboutX(-0.3 * std::sin(p));
    rot[rig.find(side ? "lowerarm_r" : "lowerarm_l")] = aboutX(0.25);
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
};

extern template class eemc::EmotionController<game::Rig>;
