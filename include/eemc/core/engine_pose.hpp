#pragma once
// Poses as an engine stores them. EmotionController::update() reads the game's pose and writes its own
// back joint by joint, in the pass that turns them into its working pose and back anyway, so a game
// hands over its own buffers (float storage, (x, y, z, w) quaternions, transforms with a scale beside
// them, SoA blocks) and makes no copy of its own.
//
// Two ways in (docs/engine-integration.md, "Engine poses"):
//   * the traits: SkeletonTraits<S> declares the engine's per-joint local transform and how to read and
//     write it; update() then takes spans of it (an Unreal-style array of FTransform);
//   * any storage: a PoseReader and a PoseWriter, read and written by joint index (ozz-style SoA
//     blocks, Unity-style stream handles).
#include <concepts>
#include <cstddef>
#include <span>
#include <string>

#include <eemc/core/math.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/core/result.hpp>
#include <eemc/core/skeleton_traits.hpp>

namespace eemc {

// A pose read joint by joint: local translation (skeleton units, in the parent's bind frame) and local
// unit rotation, in EEMC's types. An engine quaternion stored (x, y, z, w) is read as Quat(w, x, y, z).
template <class P>
concept PoseReader = requires(const P& p, int joint) {
  { p.jointCount() } -> std::convertible_to<int>;
  { p.translation(joint) } -> std::convertible_to<Vec3>;
  { p.rotation(joint) } -> std::convertible_to<Quat>;
};

// A pose written joint by joint, each joint once per update(); what the writer leaves alone (a scale)
// stays the engine's.
template <class P>
concept PoseWriter = requires(P& p, int joint, const Vec3& translation, const Quat& rotation) {
  { p.jointCount() } -> std::convertible_to<int>;
  p.set(joint, translation, rotation);
};

// Optional in a SkeletonTraits<S> specialisation: the engine's own local transform, so that update()
// takes std::span<const LocalTransform> in and std::span<LocalTransform> out:
//   using LocalTransform = MyTransform;                   // what the engine's pose arrays hold per joint
//   static Vec3 localTranslation(const LocalTransform&);  // skeleton units, the parent's bind frame
//   static Quat localRotation(const LocalTransform&);     // Quat(t.q[3], t.q[0], t.q[1], t.q[2]) for (x, y, z, w) storage
//   static void setLocal(LocalTransform&, const Vec3& translation, const Quat& rotation);  // narrows to the engine's type
template <class S>
concept DeclaresLocalTransform = requires {
  typename SkeletonTraits<S>::LocalTransform;
}
&&requires(const typename SkeletonTraits<S>::LocalTransform& in, typename SkeletonTraits<S>::LocalTransform& out, const Vec3& t, const Quat& r) {
  { SkeletonTraits<S>::localTranslation(in) } -> std::convertible_to<Vec3>;
  { SkeletonTraits<S>::localRotation(in) } -> std::convertible_to<Quat>;
  SkeletonTraits<S>::setLocal(out, t, r);
};

namespace detail {
// Stands in for a LocalTransform where the traits declare none (update() on it does not compile).
struct NoLocalTransform {};
template <class S>
struct LocalTransformOf {
  using type = NoLocalTransform;
};
template <class S>
requires DeclaresLocalTransform<S>
struct LocalTransformOf<S> {
  using type = typename SkeletonTraits<S>::LocalTransform;
};
}  // namespace detail

// The engine's transforms through the traits (DeclaresLocalTransform), as a reader and as a writer.
template <class S>
requires DeclaresLocalTransform<S>
struct TransformPoseReader {
  std::span<const typename SkeletonTraits<S>::LocalTransform> joints;
  int jointCount() const { return static_cast<int>(joints.size()); }
  Vec3 translation(int j) const { return SkeletonTraits<S>::localTranslation(joints[static_cast<std::size_t>(j)]); }
  Quat rotation(int j) const { return SkeletonTraits<S>::localRotation(joints[static_cast<std::size_t>(j)]); }
};
template <class S>
requires DeclaresLocalTransform<S>
struct TransformPoseWriter {
  std::span<typename SkeletonTraits<S>::LocalTransform> joints;
  int jointCount() const { return static_cast<int>(joints.size()); }
  void set(int j, const Vec3& t, const Quat& r) const { SkeletonTraits<S>::setLocal(joints[static_cast<std::size_t>(j)], t, r); }
};

// EEMC's own layout, double-precision spans, as a reader and a writer. jointCount() is -1 when the two
// spans differ in length.
struct PoseSpans {
  std::span<const Vec3> translations;
  std::span<const Quat> rotations;
  int jointCount() const { return translations.size() == rotations.size() ? static_cast<int>(rotations.size()) : -1; }
  Vec3 translation(int j) const { return translations[static_cast<std::size_t>(j)]; }
  Quat rotation(int j) const { return rotations[static_cast<std::size_t>(j)]; }
};
struct MutablePoseSpans {
  std::span<Vec3> translations;
  std::span<Quat> rotations;
  int jointCount() const { return translations.size() == rotations.size() ? static_cast<int>(rotations.size()) : -1; }
  void set(int j, const Vec3& t, const Quat& r) const {
    translations[static_cast<std::size_t>(j)] = t;
    rotations[static_cast<std::size_t>(j)] = r;
  }
};

// validatePose() on any storage: the same checks, each joint read once; names the first bad joint.
template <HumanoidSkeleton S, PoseReader P>
Status validatePose(const S& skeleton, const P& pose) {
  const int n = SkeletonTraits<S>::jointCount(skeleton);
  const int count = pose.jointCount();
  if (count != n)
    return makeError(ErrorCode::kInvalidArgument,
                     "pose has " + (count < 0 ? std::string("translations and rotations of different counts") : std::to_string(count) + " joints") +
                         "; skeleton has " + std::to_string(n) + " joints");
  for (int j = 0; j < n; ++j) {
    const Vec3 t(pose.translation(j));
    const Quat q(pose.rotation(j));
    if (!detail::poseJointOk(t, q)) return detail::checkPoseJoint(j, t, q);
  }
  return {};
}

}  // namespace eemc
