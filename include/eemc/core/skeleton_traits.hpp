#pragma once
// What an engine skeleton must expose to EEMC. Specialise SkeletonTraits<YourSkeleton> when you
// cannot (or do not want to) add the member functions the primary template forwards to; the
// HumanoidSkeleton concept checks the traits, never the type itself.
#include <concepts>
#include <cstdint>
#include <string>

#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/math.hpp>

namespace eemc {

// Which way a rig's axes turn: right-handed (EEMC's own frame, BVH, Blender, Maya) or left-handed
// (Unity, Unreal). A left-handed rig is mirrored into a right-handed one and back (right_handed_view.hpp).
enum class Handedness : std::uint8_t { kRight, kLeft };

// The return types are deduced from the members, so a type without them fails the concept
// instead of breaking the build inside the traits.
//
// Conventions (docs/engine-integration.md, "Your skeleton, through SkeletonTraits"):
//   * Vec3 and Quat are double-precision glm (core/math.hpp). A Quat is glm's: constructed as
//     Quat(w, x, y, z), w first, where most engines write (x, y, z, w); its memory order is glm's
//     configuration's (x, y, z, w unless GLM_FORCE_QUAT_DATA_WXYZ), so convert member by member
//     (q.w, q.x, q.y, q.z), never by copying the bytes.
//   * A joint's rest offset and its pose translation are expressed in its parent's bind frame: the
//     parent's frame after the parent's own rest (or posed) rotation, as forward kinematics composes
//     them, worldPos(j) = worldPos(parent) + worldRot(parent) * offset(j), in skeleton units.
template <class S>
struct SkeletonTraits {
  template <class T = S>
  static auto jointCount(const T& s) -> decltype(int(s.jointCount())) {
    return s.jointCount();
  }
  // -1 for the root; parents come before their children.
  template <class T = S>
  static auto parent(const T& s, int joint) -> decltype(int(s.parent(joint))) {
    return s.parent(joint);
  }
  // The joint's translation from its parent at rest, in the parent's bind frame, skeleton units.
  template <class T = S>
  static auto restOffset(const T& s, int joint) -> decltype(Vec3(s.restOffset(joint))) {
    return s.restOffset(joint);
  }
  template <class T = S>
  static auto roleJoint(const T& s, Role role) -> decltype(int(s.roleJoint(role))) {
    return s.roleJoint(role);
  }  // -1 when unmapped
  template <class T = S>
  static auto upAxis(const T& s) -> decltype(Axis(s.upAxis())) {
    return s.upAxis();
  }
  template <class T = S>
  static auto metresPerUnit(const T& s) -> decltype(double(s.metresPerUnit())) {
    return s.metresPerUnit();
  }
  // Optional: the joint's local rotation in the rest (bind) pose, native axes, relative to its parent's
  // bind frame; a Quat(w, x, y, z). Engine rigs, whose bone frames are turned at rest, give it; without
  // it the rest pose has identity local rotations (BVH).
  template <class T = S>
  static auto restRotation(const T& s, int joint) -> decltype(Quat(s.restRotation(joint))) {
    return s.restRotation(joint);
  }
  // Optional: Handedness::kLeft for a left-handed rig; without it the rig is right-handed.
  template <class T = S>
  static auto handedness(const T& s) -> decltype(Handedness(s.handedness())) {
    return s.handedness();
  }
  // Optional: the joint's name, for error messages only (a copy: the rig may build it on the fly).
  // Without it errors name a joint by its index and its parent's.
  template <class T = S>
  static auto jointName(const T& s, int joint) -> decltype(std::string(s.jointName(joint))) {
    return std::string(s.jointName(joint));
  }
};

template <class S>
concept HumanoidSkeleton = requires(const S& s, int joint, Role role) {
  { SkeletonTraits<S>::jointCount(s) } -> std::convertible_to<int>;
  { SkeletonTraits<S>::parent(s, joint) } -> std::convertible_to<int>;
  { SkeletonTraits<S>::restOffset(s, joint) } -> std::convertible_to<Vec3>;
  { SkeletonTraits<S>::roleJoint(s, role) } -> std::convertible_to<int>;
  { SkeletonTraits<S>::upAxis(s) } -> std::convertible_to<Axis>;
  { SkeletonTraits<S>::metresPerUnit(s) } -> std::convertible_to<double>;
};

// The rest rotation of a joint: the traits' restRotation when the rig has one, else identity.
template <HumanoidSkeleton S>
Quat restRotationOf(const S& s, int joint) {
  if constexpr (requires(const S& x, int j) { SkeletonTraits<S>::restRotation(x, j); })
    return Quat(SkeletonTraits<S>::restRotation(s, joint));
  else
    return Quat(1, 0, 0, 0);
}

// Whether the rig's traits say which way its axes turn (then the controller works through a
// RightHandedView), and which way: right-handed unless they say otherwise.
template <class S>
concept DeclaresHandedness = requires(const S& s) {
  SkeletonTraits<S>::handedness(s);
};
template <HumanoidSkeleton S>
Handedness handednessOf(const S& s) {
  if constexpr (DeclaresHandedness<S>)
    return Handedness(SkeletonTraits<S>::handedness(s));
  else
    return Handedness::kRight;
}

// Whether the rig's traits name its joints (SkeletonTraits::jointName).
template <class S>
concept NamesJoints = requires(const S& s, int joint) {
  { SkeletonTraits<S>::jointName(s, joint) } -> std::convertible_to<std::string>;
};

template <HumanoidSkeleton S>
CanonicalFrame canonicalFrameOf(const S& s) {
  return {SkeletonTraits<S>::upAxis(s), SkeletonTraits<S>::metresPerUnit(s)};
}

}  // namespace eemc
