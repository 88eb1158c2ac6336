#pragma once
// An engine-style skeleton for tests: the same body and motion as a clip's skeleton, but with every
// joint's frame turned at rest by a random bind rotation, other joint names, another up axis and other
// units (say Z up, inches, CMU names), plugged in through SkeletonTraits like a game's own rig. Poses
// convert both ways, so a result on the test rig can be compared with the same result on the original.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <eemc/bvh/skeleton.hpp>
#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/math.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/core/skeleton_traits.hpp>

#include "cmu_style_rig.hpp"

namespace eemc::test {

struct TestRig {
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<Vec3> offsets;  // native units, each in its parent's (turned) frame
  std::vector<Quat> rests;    // local rotations at rest: the turned frames' bind pose
  RoleMap roles{};
  Axis up = Axis::kY;
  double unit = 1.0;  // metres per unit
  Handedness hand = Handedness::kRight;

  int jointCount() const { return static_cast<int>(parents.size()); }
  int parent(int j) const { return parents[static_cast<std::size_t>(j)]; }
  Vec3 restOffset(int j) const { return offsets[static_cast<std::size_t>(j)]; }
  Quat restRotation(int j) const { return rests[static_cast<std::size_t>(j)]; }
  int roleJoint(Role r) const { return roles[index(r)]; }
  Axis upAxis() const { return up; }
  double metresPerUnit() const { return unit; }
  Handedness handedness() const { return hand; }
};

struct RigConversion {
  TestRig rig;
  std::vector<Quat> bind;     // per joint: its frame's turn at rest (native = original * bind)
  Quat toNative{1, 0, 0, 0};  // canonical (Y up) directions to the rig's native ones
  int mirrorAxis = -1;        // a left-handed rig: the native axis negated after the turns above
};

// A left-handed rig's coordinates from right-handed ones (and back): one axis negated, rotations
// conjugated by that mirror.
inline Vec3 mirrored(Vec3 v, int axis) {
  if (axis >= 0) v[axis] = -v[axis];
  return v;
}
inline Quat mirrored(const Quat& q, int axis) {
  if (axis < 0) return q;
  Vec3 v = -Vec3(q.x, q.y, q.z);
  v[axis] = -v[axis];
  return Quat(q.w, v.x, v.y, v.z);
}

// `source`: a skeleton in metres, Y up, with its roles mapped. The result has random bind rotations
// (seeded), CMU names, `up` as its up axis and `unit` metres per unit.
inline RigConversion convertRig(const Skeleton& source, Axis up, double unit, std::uint32_t seed, Handedness hand = Handedness::kRight) {
  RigConversion c;
  c.toNative = glm::conjugate(CanonicalFrame{up, 1.0}.rotationToCanonical());
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const int n = source.jointCount();
  c.bind.resize(static_cast<std::size_t>(n));
  for (auto& q : c.bind) q = glm::normalize(Quat(g(rng), g(rng), g(rng), g(rng)));
  for (int j = 0; j < n; ++j) {
    const int p = source.parent(j);
    c.rig.names.push_back(tools::cmuJointName(source.jointName(j)));
    c.rig.parents.push_back(p);
    const Quat parentBind = p >= 0 ? c.bind[static_cast<std::size_t>(p)] : glm::conjugate(c.toNative);
    c.rig.offsets.push_back(glm::conjugate(parentBind) * source.restOffset(j) / unit);
    // The source's rest (identity) in the turned frames, as toRig() turns every pose.
    c.rig.rests.push_back(glm::normalize(glm::conjugate(parentBind) * c.bind[static_cast<std::size_t>(j)]));
  }
  for (std::size_t r = 0; r < kRoleCount; ++r) c.rig.roles[r] = source.roleJoint(static_cast<Role>(r));
  c.rig.up = up;
  c.rig.unit = unit;
  c.rig.hand = hand;
  if (hand == Handedness::kLeft) {
    // The native axis that maps onto EEMC's forward one (Z for Y up, Y for Z up): the axis
    // RightHandedView mirrors back. (Another horizontal axis would differ from it by a half turn
    // about the vertical.)
    c.mirrorAxis = up == Axis::kZ ? 1 : 2;
    for (auto& o : c.rig.offsets) o = mirrored(o, c.mirrorAxis);
    for (auto& q : c.rig.rests) q = mirrored(q, c.mirrorAxis);
  }
  return c;
}

// A pose of the source skeleton (metres, Y up) as the test rig's pose, and back.
inline Pose toRig(const RigConversion& c, const Pose& pose) {
  Pose out(pose.jointCount());
  for (int j = 0; j < pose.jointCount(); ++j) {
    const int p = c.rig.parents[static_cast<std::size_t>(j)];
    const Quat parentBind = p >= 0 ? c.bind[static_cast<std::size_t>(p)] : glm::conjugate(c.toNative);
    out.rotations[static_cast<std::size_t>(j)] =
        glm::normalize(glm::conjugate(parentBind) * pose.rotations[static_cast<std::size_t>(j)] * c.bind[static_cast<std::size_t>(j)]);
    out.translations[static_cast<std::size_t>(j)] = glm::conjugate(parentBind) * pose.translations[static_cast<std::size_t>(j)] / c.rig.unit;
    out.translations[static_cast<std::size_t>(j)] = mirrored(out.translations[static_cast<std::size_t>(j)], c.mirrorAxis);
    out.rotations[static_cast<std::size_t>(j)] = mirrored(out.rotations[static_cast<std::size_t>(j)], c.mirrorAxis);
  }
  return out;
}

inline Pose fromRig(const RigConversion& c, const Pose& pose) {
  Pose out(pose.jointCount());
  for (int j = 0; j < pose.jointCount(); ++j) {
    const int p = c.rig.parents[static_cast<std::size_t>(j)];
    const Quat parentBind = p >= 0 ? c.bind[static_cast<std::size_t>(p)] : glm::conjugate(c.toNative);
    const Quat r = mirrored(pose.rotations[static_cast<std::size_t>(j)], c.mirrorAxis);
    const Vec3 t = mirrored(pose.translations[static_cast<std::size_t>(j)], c.mirrorAxis);
    out.rotations[static_cast<std::size_t>(j)] = glm::normalize(parentBind * r * glm::conjugate(c.bind[static_cast<std::size_t>(j)]));
    out.translations[static_cast<std::size_t>(j)] = parentBind * t * c.rig.unit;
  }
  return out;
}

}  // namespace eemc::test
