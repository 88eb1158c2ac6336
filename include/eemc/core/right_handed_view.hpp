#pragma once
// A left-handed rig seen in a right-handed world. EEMC measures and edits in a right-handed frame
// (docs/method.md, Skeleton and roles); a rig whose SkeletonTraits declare Handedness::kLeft (Unity,
// Unreal) is handled through this view: one native axis is mirrored (the one that maps onto EEMC's
// forward axis), which turns the rig's coordinates into a right-handed description of the same body.
// Rest offsets and rest rotations are mirrored here; poses are mirrored on the way in and out by
// mirrorPose() (the map is its own inverse). A right-handed rig's view changes nothing.
#include <algorithm>
#include <cstddef>
#include <span>
#include <type_traits>

#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/math.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/core/skeleton_traits.hpp>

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
  std::string jointName(int joint) const requires NamesJoints<S> { return T::jointName(*skeleton_, joint); }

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

// The rig as EEMC works on it: the skeleton itself, or, when its traits declare a handedness, the
// skeleton seen right-handed through a RightHandedView held here. Poses cross between the rig's own
// frame and the working one with convertPose(), either way.
template <HumanoidSkeleton S>
class RightHandedRig {
  static constexpr bool kViewed = DeclaresHandedness<S>;

 public:
  using View = std::conditional_t<kViewed, RightHandedView<S>, S>;

  explicit RightHandedRig(const S& skeleton) : store_(make(skeleton)) {}

  const View& view() const {
    if constexpr (kViewed)
      return store_;
    else
      return *store_;
  }
  bool mirrors() const {
    if constexpr (kViewed)
      return store_.mirrors();
    else
      return false;
  }
  // A mirror for a left-handed rig (its own inverse, so one function serves both ways), else a copy.
  // In and out may alias.
  void convertPose(std::span<const Vec3> translations, std::span<const Quat> rotations, std::span<Vec3> outT, std::span<Quat> outR) const {
    if constexpr (kViewed) {
      if (store_.mirrors()) return store_.mirrorPose(translations, rotations, outT, outR);
    }
    std::copy(translations.begin(), translations.end(), outT.begin());
    std::copy(rotations.begin(), rotations.end(), outR.begin());
  }
  // One joint's translation and rotation, in place: what convertPose() does to each joint.
  void convertJoint(Vec3& translation, Quat& rotation) const {
    if constexpr (kViewed) {
      if (store_.mirrors()) {
        translation = store_.mirror(translation);
        rotation = store_.mirror(rotation);
      }
    }
  }
  void convertPose(const Pose& in, Pose& out) const {
    convertPose(std::span<const Vec3>(in.translations), std::span<const Quat>(in.rotations), std::span<Vec3>(out.translations),
                std::span<Quat>(out.rotations));
  }

 private:
  static auto make(const S& skeleton) {
    if constexpr (kViewed)
      return View(skeleton);
    else
      return &skeleton;
  }
  std::conditional_t<kViewed, View, const S*> store_;
};

}  // namespace eemc
