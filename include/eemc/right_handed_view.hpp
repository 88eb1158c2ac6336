#pragma once
// A left-handed rig seen in a right-handed world. EEMC measures and edits in a right-handed frame
// (docs/method.md, Skeleton and roles); a rig whose SkeletonTraits declare Handedness::kLeft (Unity,
// Unreal) is handled through this view: one native axis is mirrored (the one that maps onto EEMC's
// forward axis), which turns the rig's coordinates into a right-handed description of the same body.
// Rest offsets and rest rotations are mirrored here; poses are mirrored on the way in and out by
// mirrorPose() (the map is its own inverse). A right-handed rig's view changes nothing.
#include <cstddef>
#include <span>

#include <eemc/humanoid_roles.hpp>
#include <eemc/math.hpp>
#include <eemc/skeleton_traits.hpp>

namespace eemc {

template <HumanoidSkeleton S>
class RightHandedView {
  using T = SkeletonTraits<S>;

 public:
  explicit RightHandedView(const S& skeleton)
      : skeleton_(&skeleton), mirrored_(handednessOf(skeleton) == Handedness::kLeft), axis_(forwardAxisIndex(T::upAxis(skeleton))) {}

  int jointCount() const { return T::jointCount(*skeleton_); }
  int parent(int joint) const { return T::parent(*skeleton_, joint); }
  Vec3 restOffset(int joint) const { return mirror(Vec3(T::restOffset(*skeleton_, joint))); }
  Quat restRotation(int joint) const { return mirror(restRotationOf(*skeleton_, joint)); }
  int roleJoint(Role role) const { return T::roleJoint(*skeleton_, role); }
  Axis upAxis() const { return T::upAxis(*skeleton_); }
  double metresPerUnit() const { return T::metresPerUnit(*skeleton_); }

  bool mirrors() const { return mirrored_; }
  // The native axis that is negated (0 = x, 1 = y, 2 = z): the one EEMC's forward axis comes from.
  int mirroredAxis() const { return axis_; }

  Vec3 mirror(Vec3 v) const {
    if (mirrored_) v[axis_] = -v[axis_];
    return v;
  }
  // A rotation R seen through the mirror M is M R M: the same angle about the mirrored axis, turned the
  // other way, i.e. the quaternion's vector part mirrored and negated.
  Quat mirror(const Quat& q) const {
    if (!mirrored_) return q;
    Vec3 v(q.x, q.y, q.z);
    v = -v;
    v[axis_] = -v[axis_];
    return Quat(q.w, v.x, v.y, v.z);
  }
  // A pose (local translations and rotations) into the other handedness; in and out may alias.
  void mirrorPose(std::span<const Vec3> translations, std::span<const Quat> rotations, std::span<Vec3> outTranslations,
                  std::span<Quat> outRotations) const {
    for (std::size_t j = 0; j < translations.size(); ++j) {
      outTranslations[j] = mirror(translations[j]);
      outRotations[j] = mirror(rotations[j]);
    }
  }

 private:
  // EEMC's canonical frame is Y up, Z forward; the native axis that becomes canonical Z (CanonicalFrame).
  static int forwardAxisIndex(Axis up) { return up == Axis::kZ ? 1 : 2; }

  const S* skeleton_;
  bool mirrored_ = false;
  int axis_ = 2;
};

}  // namespace eemc
