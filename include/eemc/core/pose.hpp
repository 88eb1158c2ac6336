#pragma once
// A pose is one local translation and one local rotation per joint (translations[0] is the root
// translation; for other joints it is the rest offset unless the motion animates it). Forward
// kinematics writes world transforms into caller-provided spans and never allocates.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include <eemc/core/heading_frame.hpp>
#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/impl/number_text.hpp>
#include <eemc/core/math.hpp>
#include <eemc/core/result.hpp>
#include <eemc/core/skeleton_traits.hpp>

namespace eemc {

struct Pose {
  std::vector<Vec3> translations;  // local, skeleton units
  std::vector<Quat> rotations;     // local, unit quaternions

  Pose() = default;
  explicit Pose(int jointCount)
      : translations(static_cast<std::size_t>(jointCount), Vec3(0.0)), rotations(static_cast<std::size_t>(jointCount), Quat(1, 0, 0, 0)) {}
  int jointCount() const { return static_cast<int>(rotations.size()); }
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.translations, s.rotations);
  }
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

namespace detail {
// One joint of a pose: finite, its translation within kMaxPoseTranslation, its rotation of unit length.
// Whether checkPoseJoint() would pass: the per-frame path checks this and builds a message only on failure.
// (The comparisons fail for NaN and infinity, so they check finiteness too.)
inline bool poseJointOk(const Vec3& t, const Quat& q) {
  const double ax = std::abs(t.x), ay = std::abs(t.y), az = std::abs(t.z);  // (no calls inside the & below: Clang's -Wbitwise-instead-of-logical)
  const bool unit = isUnitQuaternion(q);
  return (ax <= kMaxPoseTranslation) & (ay <= kMaxPoseTranslation) & (az <= kMaxPoseTranslation) & unit;  // all tested, without a branch
}
inline Status checkPoseJoint(int j, const Vec3& t, const Quat& q) {
  if (!isFinite(t)) return makeError(ErrorCode::kInvalidArgument, "pose: joint " + std::to_string(j) + " translation is not finite");
  if (!isFinite(q)) return makeError(ErrorCode::kInvalidArgument, "pose: joint " + std::to_string(j) + " rotation is not finite");
  if (!(std::max({std::abs(t.x), std::abs(t.y), std::abs(t.z)}) <= kMaxPoseTranslation))
    return makeError(ErrorCode::kInvalidArgument, "pose: joint " + std::to_string(j) + " translation is beyond 1e7 skeleton units");
  if (!isUnitQuaternion(q))
    return makeError(ErrorCode::kInvalidArgument,
                     "pose: joint " + std::to_string(j) + " rotation is not a unit quaternion (norm " + std::to_string(quaternionNorm(q)) + ")");
  return {};
}
}  // namespace detail

// Checks that a pose fits the skeleton and holds finite translations within kMaxPoseTranslation and
// unit rotations (within kQuaternionNormTolerance); names the first bad joint. (Any other storage:
// engine_pose.hpp.)
template <HumanoidSkeleton S>
Status validatePose(const S& skeleton, std::span<const Vec3> translations, std::span<const Quat> rotations) {
  const int n = SkeletonTraits<S>::jointCount(skeleton);
  if (static_cast<int>(translations.size()) != n || static_cast<int>(rotations.size()) != n)
    return makeError(ErrorCode::kInvalidArgument, "pose has " + std::to_string(rotations.size()) + " rotations and " +
                                                      std::to_string(translations.size()) + " translations; skeleton has " + std::to_string(n) +
                                                      " joints");
  bool ok = true;  // every joint tested without a branch each: bad poses are rare, the message is found after
  for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) ok &= detail::poseJointOk(translations[j], rotations[j]);
  if (ok) return {};
  for (int j = 0; j < n; ++j) {
    const Vec3& t = translations[static_cast<std::size_t>(j)];
    const Quat& q = rotations[static_cast<std::size_t>(j)];
    if (!detail::poseJointOk(t, q)) return detail::checkPoseJoint(j, t, q);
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
  forwardKinematics(skeleton, std::span<const Vec3>(pose.translations), std::span<const Quat>(pose.rotations), worldPositions, worldRotations);
}

// Where the chest role sits: this far up the spine, from the pelvis joint to the neck joint, as a
// fraction of the spine's rest length (bone by bone). It is where the Bandai-Namco rigs' chest joint
// sits, the rigs the models learned from; rigs differ in which spine joint they call the chest (one
// with a single spine joint maps it 9 cm lower), and a chest taken from the mapped joint carries that
// choice into every distance and volume the classifier reads.
inline constexpr double kChestSpineFraction = (15.7357 + 8.99373) / (15.7357 + 8.99373 + 16.3773);
// A spine joint this close to that point (as a fraction of the spine's length) is taken as it is.
inline constexpr double kChestSnapFraction = 0.02;

namespace detail {

// The chest role's position (world): on the spine's polyline, kChestSpineFraction of its rest
// length up from the pelvis joint. Falls back to the mapped chest joint when the neck joint is not
// below the pelvis joint within 32 joints.
template <HumanoidSkeleton S>
Vec3 chestOnSpine(const S& skeleton, std::span<const Vec3> worldPositions) {
  using T = SkeletonTraits<S>;
  const int pelvis = T::roleJoint(skeleton, Role::kPelvis), neck = T::roleJoint(skeleton, Role::kNeck);
  const Vec3 mapped = worldPositions[static_cast<std::size_t>(T::roleJoint(skeleton, Role::kChest))];
  constexpr int kMaxChain = 32;
  int chain[kMaxChain];      // neck first, up to the pelvis
  double length[kMaxChain];  // rest length from each chain joint up to its parent
  int n = 0;
  double total = 0.0;
  for (int j = neck; j != pelvis; j = T::parent(skeleton, j)) {
    if (j < 0 || n == kMaxChain - 1) return mapped;
    chain[n] = j;
    length[n] = glm::length(Vec3(T::restOffset(skeleton, j)));
    total += length[n++];
  }
  chain[n++] = pelvis;
  if (!(total > 0.0)) return mapped;
  // Walk down from the neck: the chest is (1 - fraction) of the length below it.
  double below = (1.0 - kChestSpineFraction) * total;
  for (int k = 0; k + 1 < n; ++k) {
    const auto upper = static_cast<std::size_t>(chain[k]), lower = static_cast<std::size_t>(chain[k + 1]);
    if (std::abs(below) <= kChestSnapFraction * total) return worldPositions[upper];
    if (below <= length[k]) {
      if (std::abs(length[k] - below) <= kChestSnapFraction * total) return worldPositions[lower];
      return glm::mix(worldPositions[upper], worldPositions[lower], below / length[k]);
    }
    below -= length[k];
  }
  return worldPositions[static_cast<std::size_t>(pelvis)];
}

}  // namespace detail

// Role positions in EEMC's canonical frame (Y up, metres) from world joint positions. Every role is
// its mapped joint's position but the chest, which is placed by the spine's proportions
// (kChestSpineFraction) whichever joint a rig maps as its chest.
template <HumanoidSkeleton S>
void canonicalRolePositions(const S& skeleton, std::span<const Vec3> worldPositions, PerRole<Vec3>& out) {
  using T = SkeletonTraits<S>;
  const CanonicalFrame frame = canonicalFrameOf(skeleton);
  for (std::size_t r = 0; r < kRoleCount; ++r)
    out[r] = frame.toCanonical(worldPositions[static_cast<std::size_t>(T::roleJoint(skeleton, static_cast<Role>(r)))]);
  out[index(Role::kChest)] = frame.toCanonical(detail::chestOnSpine(skeleton, worldPositions));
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
  for (int j : map)
    if (j < 0) return detail::missingRolesError(map, "skeleton");
  return {};
}

namespace detail {
// A joint as errors name it: "joint 5 'calf_l'" when the traits name joints; else "joint 5", followed,
// when `withParent`, by "(child of joint 4)" or "(the root)" so that the rig's author can find it.
template <HumanoidSkeleton S>
std::string jointLabel(const S& skeleton, int j, bool withParent = true) {
  std::string label = "joint " + std::to_string(j);
  if constexpr (NamesJoints<S>) {
    return label + " '" + escapeControlCharacters(SkeletonTraits<S>::jointName(skeleton, j)) + "'";
  } else {
    if (!withParent) return label;
    const int p = SkeletonTraits<S>::parent(skeleton, j);
    return label + (p < 0 ? " (the root)" : " (child of joint " + std::to_string(p) + ")");
  }
}
}  // namespace detail

template <HumanoidSkeleton S>
Status validateRoleLayout(const S& skeleton);

// Everything EEMC assumes of a skeleton before it runs on it: joints listed parents first (forward
// kinematics walks them in order once), finite rest offsets, positive finite units, every role mapped to
// a joint, the roles laid out as on a body (validateRoleLayout). Errors name the joint: by name when the
// traits give names (SkeletonTraits::jointName), else by index and its parent's.
template <HumanoidSkeleton S>
Status validateSkeleton(const S& skeleton) {
  using T = SkeletonTraits<S>;
  const int n = T::jointCount(skeleton);
  if (n < 1) return makeError(ErrorCode::kValidationError, "skeleton has no joints");
  auto label = [&](int j) { return detail::jointLabel(skeleton, j); };
  if (const int p = T::parent(skeleton, 0); p >= 0)
    return makeError(ErrorCode::kValidationError,
                     "skeleton: " + detail::jointLabel(skeleton, 0, false) + " must be the root (parent -1), has parent " + std::to_string(p));
  for (int j = 1; j < n; ++j) {
    const int p = T::parent(skeleton, j);
    if (p >= j || p < -1)
      return makeError(ErrorCode::kValidationError, "skeleton: " + detail::jointLabel(skeleton, j, false) + " has parent " +
                                                        (p < n && p >= 0 ? detail::jointLabel(skeleton, p, false) : std::to_string(p)) +
                                                        (p >= j && p < n ? ", which is listed after it" : ", which is not a joint") +
                                                        "; list every parent before its children");
    if (p < 0)
      return makeError(ErrorCode::kValidationError, "skeleton: " + detail::jointLabel(skeleton, j, false) + " is a second root; one root only");
    if (!isFinite(T::restOffset(skeleton, j)))
      return makeError(ErrorCode::kValidationError, "skeleton: " + label(j) + " has a non-finite rest offset");
  }
  for (int j = 0; j < n; ++j) {
    const Quat q = restRotationOf(skeleton, j);
    if (!isUnitQuaternion(q))
      return makeError(ErrorCode::kValidationError, "skeleton: " + label(j) + " has a rest rotation of norm " + std::to_string(quaternionNorm(q)) +
                                                        " (a unit quaternion is needed)");
  }
  const double unit = T::metresPerUnit(skeleton);
  if (!(unit > 0.0 && std::isfinite(unit)))
    return makeError(ErrorCode::kValidationError, "skeleton: metres per unit must be finite and > 0, got " + std::to_string(unit));
  if (auto st = validateRoles(skeleton); !st) return st;
  return validateRoleLayout(skeleton);
}

// The role positions of the rest pose (canonical frame). Allocates: call once per skeleton.
template <HumanoidSkeleton S>
PerRole<Vec3> restRolePositions(const S& skeleton) {
  const Pose rest = restPose(skeleton);
  std::vector<Vec3> wp(rest.rotations.size());
  std::vector<Quat> wr(rest.rotations.size());
  forwardKinematics(skeleton, rest, wp, wr);
  PerRole<Vec3> roles{};
  canonicalRolePositions(skeleton, wp, roles);
  return roles;
}

// Body scale L (docs/method.md) in metres, from the rest pose. Allocates: call once per skeleton.
template <HumanoidSkeleton S>
double bodyScaleOf(const S& skeleton) {
  return bodyScaleFromRest(restRolePositions(skeleton));
}

// In the rest pose no role lies farther than this many leg lengths (L) from the pelvis: a human's wrists
// lie about 1.2 L away, and a bone beyond it is a typing error or a hostile file.
inline constexpr double kMaxRoleReachInLegs = 4.0;

// The roles lie on a body: the spine one chain (pelvis above chest above neck), each limb one chain
// (shoulder above elbow above wrist, hip above knee above ankle), the arms below the chest, the legs
// below the pelvis but not below the chest; and in the rest pose no role lies more than
// kMaxRoleReachInLegs leg lengths from the pelvis (legs of no length, or of one that overflows, are left
// to the body scale's own checks: checkBodyScale, the IK). The roles must be mapped (validateRoles).
// Allocates (the rest pose).
template <HumanoidSkeleton S>
Status validateRoleLayout(const S& skeleton) {
  using T = SkeletonTraits<S>;
  auto joint = [&](Role r) { return T::roleJoint(skeleton, r); };
  auto above = [&](Role a, Role r) {
    for (int p = T::parent(skeleton, joint(r)); p >= 0; p = T::parent(skeleton, p))
      if (p == joint(a)) return true;
    return false;
  };
  auto name = [](Role r) { return std::string(roleName(r)); };
  static constexpr Role kChains[5][3] = {{Role::kPelvis, Role::kChest, Role::kNeck},
                                         {Role::kLeftShoulder, Role::kLeftElbow, Role::kLeftWrist},
                                         {Role::kRightShoulder, Role::kRightElbow, Role::kRightWrist},
                                         {Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle},
                                         {Role::kRightHip, Role::kRightKnee, Role::kRightAnkle}};
  for (const auto& c : kChains)
    if (!above(c[0], c[1]) || !above(c[1], c[2]))
      return makeError(ErrorCode::kValidationError, "skeleton: roles " + name(c[0]) + ", " + name(c[1]) + " and " + name(c[2]) +
                                                        " are not one chain (each an ancestor of the next)");
  for (const Role shoulder : {Role::kLeftShoulder, Role::kRightShoulder})
    if (!above(Role::kChest, shoulder))
      return makeError(ErrorCode::kValidationError, "skeleton: role " + name(shoulder) + " does not hang from the chest");
  for (const Role hip : {Role::kLeftHip, Role::kRightHip})
    if (!above(Role::kPelvis, hip) || above(Role::kChest, hip))
      return makeError(ErrorCode::kValidationError, "skeleton: role " + name(hip) + " does not hang from the pelvis below the chest");
  const PerRole<Vec3> rest = restRolePositions(skeleton);
  const double L = bodyScaleFromRest(rest);
  if (!(L > 1e-6) || !std::isfinite(L)) return {};  // no proportions to judge: the body scale's own checks say why
  for (std::size_t r = 0; r < kRoleCount; ++r) {
    const double reach = glm::length(rest[r] - rest[index(Role::kPelvis)]) / L;
    if (!(reach <= kMaxRoleReachInLegs))
      return makeError(ErrorCode::kValidationError, "skeleton: in the rest pose " + std::string(kRoleNames[r]) + " lies " +
                                                        detail::shortestNumber(reach) + " leg lengths from the pelvis, a human's roles within " +
                                                        detail::shortestNumber(kMaxRoleReachInLegs) + " (a bone of implausible length)");
  }
  return {};
}

}  // namespace eemc
