#pragma once
// What an engine skeleton must expose to EEMC. Specialise SkeletonTraits<YourSkeleton> when you
// cannot (or do not want to) add the member functions the primary template forwards to; the
// HumanoidSkeleton concept checks the traits, never the type itself.
#include <concepts>

#include <eemc/humanoid_roles.hpp>
#include <eemc/math.hpp>

namespace eemc {

template <class S>
struct SkeletonTraits {
  static int jointCount(const S& s) { return s.jointCount(); }
  static int parent(const S& s, int joint) { return s.parent(joint); }  // -1 for the root; parents come first
  static Vec3 restOffset(const S& s, int joint) { return s.restOffset(joint); }  // skeleton units
  static int roleJoint(const S& s, Role role) { return s.roleJoint(role); }      // -1 when unmapped
  static Axis upAxis(const S& s) { return s.upAxis(); }
  static double metresPerUnit(const S& s) { return s.metresPerUnit(); }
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

template <HumanoidSkeleton S>
CanonicalFrame canonicalFrameOf(const S& s) {
  return {SkeletonTraits<S>::upAxis(s), SkeletonTraits<S>::metresPerUnit(s)};
}

}  // namespace eemc
