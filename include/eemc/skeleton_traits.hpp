#pragma once
// What an engine skeleton must expose to EEMC. Specialise SkeletonTraits<YourSkeleton> when you
// cannot (or do not want to) add the member functions the primary template forwards to; the
// HumanoidSkeleton concept checks the traits, never the type itself.
#include <concepts>

#include <eemc/humanoid_roles.hpp>
#include <eemc/math.hpp>

namespace eemc {

// The return types are deduced from the members, so a type without them fails the concept
// instead of breaking the build inside the traits.
template <class S>
struct SkeletonTraits {
  template <class T = S>
  static auto jointCount(const T& s) -> decltype(int(s.jointCount())) { return s.jointCount(); }
  // -1 for the root; parents come before their children.
  template <class T = S>
  static auto parent(const T& s, int joint) -> decltype(int(s.parent(joint))) { return s.parent(joint); }
  template <class T = S>
  static auto restOffset(const T& s, int joint) -> decltype(Vec3(s.restOffset(joint))) { return s.restOffset(joint); }  // skeleton units
  template <class T = S>
  static auto roleJoint(const T& s, Role role) -> decltype(int(s.roleJoint(role))) { return s.roleJoint(role); }  // -1 when unmapped
  template <class T = S>
  static auto upAxis(const T& s) -> decltype(Axis(s.upAxis())) { return s.upAxis(); }
  template <class T = S>
  static auto metresPerUnit(const T& s) -> decltype(double(s.metresPerUnit())) { return s.metresPerUnit(); }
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
