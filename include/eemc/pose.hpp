#pragma once
// A pose is one local translation and one local rotation per joint (translations[0] is the root
// translation; for other joints it is the rest offset unless the motion animates it). Forward
// kinematics writes world transforms into caller-provided spans and never allocates.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <span>
#include <vector>

#include <eemc/heading_frame.hpp>
#include <eemc/humanoid_roles.hpp>
#include <eemc/math.hpp>
#include <eemc/result.hpp>
#include <eemc/skeleton_traits.hpp>

namespace eemc {

struct Pose {
  std::vector<Vec3> translations;  // local, skeleton units
  std::vector<Quat> rotations;     // local, unit quaternions

  Pose() = default;
  explicit Pose(int jointCount)
      : translations(static_cast<std::size_t>(jointCount), Vec3(0.0)), rotations(static_cast<std::size_t>(jointCount), Quat(1, 0, 0, 0)) {}
  int jointCount() const { return static_cast<int>(rotations.size()); }
};

// The rest pose: rest offsets and rest rotations (identity unless the rig gives them).
template <HumanoidSkeleton S>
Pose restPose(const S& skeleton) {
  using T = SkeletonTraits<S>;
  Pose p(T::jointCount(skeleton));
  for (int j = 0; j < p.jointCount(); ++j) {
    const auto k = static_cast<std::size_t>(j);
    p.translations[k] = T::restOffset(skeleton, j);
    p.rotations[k] = restRotationOf(skeleton, j);
  }
  return p;
}

// Rotations further than this from unit length are refused rather than silently normalised: they come
// from a bug upstream (float drift after many products stays near 1e-6).
inline constexpr double kQuaternionNormTolerance = 1e-3;
// 100 km in centimetres: beyond it a translation is garbage, and squared distances would overflow.
inline constexpr double kMaxPoseTranslation = 1e7;

// A rotation within kQuaternionNormTolerance of unit length (NaN is not), and its length.
inline bool isUnitQuaternion(const Quat& q) { return std::abs(glm::dot(q, q) - 1.0) <= 2.0 * kQuaternionNormTolerance; }
inline double quaternionNorm(const Quat& q) { return std::sqrt(glm::dot(q, q)); }

// Checks that a pose fits the skeleton and holds finite translations within kMaxPoseTranslation and
// unit rotations (within kQuaternionNormTolerance); names the first bad joint.
template <HumanoidSkeleton S>
Status validatePose(const S& skeleton, std::span<const Vec3> translations, std::span<const Quat> rotations) {
  const int n = SkeletonTraits<S>::jointCount(skeleton);
  if (static_cast<int>(translations.size()) != n || static_cast<int>(rotations.size()) != n)
    return makeError(ErrorCode::kInvalidArgument, "pose has " + std::to_string(rotations.size()) + " rotations and " +
                                                      std::to_string(translations.size()) + " translations; skeleton has " +
                                                      std::to_string(n) + " joints");
  for (int j = 0; j < n; ++j) {
    const Vec3& t = translations[static_cast<std::size_t>(j)];
    const Quat& q = rotations[static_cast<std::size_t>(j)];
    if (!isFinite(t)) return makeError(ErrorCode::kInvalidArgument, "pose: joint " + std::to_string(j) + " translation is not finite");
    if (!isFinite(q)) return makeError(ErrorCode::kInvalidArgument, "pose: joint " + std::to_string(j) + " rotation is not finite");
    if (!(std::max({std::abs(t.x), std::abs(t.y), std::abs(t.z)}) <= kMaxPoseTranslation))
      return makeError(ErrorCode::kInvalidArgument, "pose: joint " + std::to_string(j) + " translation is beyond 1e7 skeleton units");
    if (!isUnitQuaternion(q))
      return makeError(ErrorCode::kInvalidArgument, "pose: joint " + std::to_string(j) + " rotation is not a unit quaternion (norm " +
                                                        std::to_string(quaternionNorm(q)) + ")");
  }
  return {};
}

// World transforms in skeleton units and axes. Spans must have jointCount() elements.
template <HumanoidSkeleton S>
void forwardKinematics(const S& skeleton, std::span<const Vec3> localTranslations, std::span<const Quat> localRotations,
                       std::span<Vec3> worldPositions, std::span<Quat> worldRotations) {
  using T = SkeletonTraits<S>;
  const int n = T::jointCount(skeleton);
  assert(static_cast<int>(localTranslations.size()) >= n && static_cast<int>(localRotations.size()) >= n);
  assert(static_cast<int>(worldPositions.size()) >= n && static_cast<int>(worldRotations.size()) >= n);
  for (int j = 0; j < n; ++j) {
    const int p = T::parent(skeleton, j);
    const auto k = static_cast<std::size_t>(j);
    if (p < 0) {
      worldPositions[k] = localTranslations[k];
      worldRotations[k] = localRotations[k];
    } else {
      const auto pk = static_cast<std::size_t>(p);
      worldPositions[k] = worldPositions[pk] + worldRotations[pk] * localTranslations[k];
      worldRotations[k] = worldRotations[pk] * localRotations[k];
    }
  }
}

template <HumanoidSkeleton S>
void forwardKinematics(const S& skeleton, const Pose& pose, std::span<Vec3> worldPositions, std::span<Quat> worldRotations) {
  forwardKinematics(skeleton, std::span<const Vec3>(pose.translations), std::span<const Quat>(pose.rotations),
                    worldPositions, worldRotations);
}

// Role positions in EEMC's canonical frame (Y up, metres) from world joint positions.
template <HumanoidSkeleton S>
void canonicalRolePositions(const S& skeleton, std::span<const Vec3> worldPositions, PerRole<Vec3>& out) {
  using T = SkeletonTraits<S>;
  const CanonicalFrame frame = canonicalFrameOf(skeleton);
  for (std::size_t r = 0; r < kRoleCount; ++r)
    out[r] = frame.toCanonical(worldPositions[static_cast<std::size_t>(T::roleJoint(skeleton, static_cast<Role>(r)))]);
}

// Fails with the list of unmapped roles, or when a role names a joint out of range.
template <HumanoidSkeleton S>
Status validateRoles(const S& skeleton) {
  using T = SkeletonTraits<S>;
  RoleMap map{};
  const int n = T::jointCount(skeleton);
  for (std::size_t r = 0; r < kRoleCount; ++r) {
    const int j = T::roleJoint(skeleton, static_cast<Role>(r));
    map[r] = (j >= 0 && j < n) ? j : -1;
  }
  for (int j : map) if (j < 0) return detail::missingRolesError(map, "skeleton");
  return {};
}

// Everything EEMC assumes of a skeleton before it runs on it: joints listed parents first (forward
// kinematics walks them in order once), finite rest offsets, positive finite units, every role mapped to
// a joint. Errors name the joint by index (the traits carry no names).
template <HumanoidSkeleton S>
Status validateSkeleton(const S& skeleton) {
  using T = SkeletonTraits<S>;
  const int n = T::jointCount(skeleton);
  if (n < 1) return makeError(ErrorCode::kValidationError, "skeleton has no joints");
  if (T::parent(skeleton, 0) >= 0) return makeError(ErrorCode::kValidationError, "skeleton: joint 0 must be the root (parent -1)");
  for (int j = 1; j < n; ++j) {
    const int p = T::parent(skeleton, j);
    if (p >= j || p < -1)
      return makeError(ErrorCode::kValidationError, "skeleton: joint " + std::to_string(j) + " has parent " + std::to_string(p) +
                                                        (p >= j ? ", which is listed after it" : ", which is not a joint") +
                                                        "; list every parent before its children");
    if (p < 0) return makeError(ErrorCode::kValidationError, "skeleton: joint " + std::to_string(j) + " is a second root; one root only");
    if (!isFinite(T::restOffset(skeleton, j)))
      return makeError(ErrorCode::kValidationError, "skeleton: joint " + std::to_string(j) + " has a non-finite rest offset");
  }
  for (int j = 0; j < n; ++j) {
    const Quat q = restRotationOf(skeleton, j);
    if (!isUnitQuaternion(q))
      return makeError(ErrorCode::kValidationError, "skeleton: joint " + std::to_string(j) + " has a rest rotation of norm " +
                                                        std::to_string(quaternionNorm(q)) + " (a unit quaternion is needed)");
  }
  const double unit = T::metresPerUnit(skeleton);
  if (!(unit > 0.0 && std::isfinite(unit)))
    return makeError(ErrorCode::kValidationError, "skeleton: metres per unit must be finite and > 0, got " + std::to_string(unit));
  return validateRoles(skeleton);
}

// Body scale L (docs/method.md) in metres, from the rest pose. Allocates: call once per skeleton.
template <HumanoidSkeleton S>
double bodyScaleOf(const S& skeleton) {
  const Pose rest = restPose(skeleton);
  std::vector<Vec3> wp(rest.rotations.size());
  std::vector<Quat> wr(rest.rotations.size());
  forwardKinematics(skeleton, rest, wp, wr);
  PerRole<Vec3> roles{};
  canonicalRolePositions(skeleton, wp, roles);
  return bodyScaleFromRest(roles);
}

}  // namespace eemc
