#pragma once
// Heading frame and body scale (docs/method.md). Inputs are canonical (Y up, metres).
#include <cmath>

#include <glm/geometric.hpp>

#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/math.hpp>

namespace eemc {

inline const Vec3 kCanonicalUp{0.0, 1.0, 0.0};  // not constexpr: glm's SIMD vectors (GLM_FORCE_INTRINSICS) are not literal types

// Origin at the pelvis, up = world up, right = horizontal (right hip - left hip) direction,
// forward = up x right, so that forward x up = right. Coordinates in this frame are
// (lateral, up, forward) = (x, y, z).
struct HeadingFrame {
  Vec3 origin{0.0};
  Vec3 right{1, 0, 0};
  Vec3 up{0, 1, 0};
  Vec3 forward{0, 0, 1};

  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.origin, s.right, s.up, s.forward);
  }

  Vec3 toLocal(const Vec3& world) const {
    const Vec3 d = world - origin;
    return {glm::dot(d, right), glm::dot(d, up), glm::dot(d, forward)};
  }
  Vec3 toWorld(const Vec3& local) const { return origin + local.x * right + local.y * up + local.z * forward; }
  Vec3 directionToWorld(const Vec3& local) const { return local.x * right + local.y * up + local.z * forward; }
};

// Returns false (and leaves `frame` as a pelvis-centred frame with the fallback orientation)
// when the hips are vertically aligned, so no horizontal lateral direction exists.
inline bool computeHeadingFrame(const Vec3& pelvis, const Vec3& leftHip, const Vec3& rightHip, HeadingFrame& frame,
                                const HeadingFrame* fallback = nullptr) {
  frame.origin = pelvis;
  frame.up = kCanonicalUp;
  Vec3 right = rightHip - leftHip;
  right -= glm::dot(right, kCanonicalUp) * kCanonicalUp;
  const double len = glm::length(right);
  if (!(len > 1e-9)) {
    if (fallback) {
      frame.right = fallback->right;
      frame.forward = fallback->forward;
    }
    return false;
  }
  frame.right = right / len;
  frame.forward = glm::cross(frame.up, frame.right);
  return true;
}

// The heading frame of a stream's next pose: `frame` holds the previous one, whose orientation is kept
// when the hips are vertically aligned. Returns false then.
inline bool followHeadingFrame(const PerRole<Vec3>& roles, HeadingFrame& frame) {
  return computeHeadingFrame(roles[index(Role::kPelvis)], roles[index(Role::kLeftHip)], roles[index(Role::kRightHip)], frame, &frame);
}

inline HeadingFrame headingFrameOf(const PerRole<Vec3>& roles) {
  HeadingFrame f;
  computeHeadingFrame(roles[index(Role::kPelvis)], roles[index(Role::kLeftHip)], roles[index(Role::kRightHip)], f);
  return f;
}

// L = mean over both sides of |hip->knee| + |knee->ankle|, from rest-pose role positions in metres.
inline double bodyScaleFromRest(const PerRole<Vec3>& rest) {
  auto leg = [&](Role hip, Role knee, Role ankle) {
    return glm::length(rest[index(knee)] - rest[index(hip)]) + glm::length(rest[index(ankle)] - rest[index(knee)]);
  };
  return 0.5 * (leg(Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle) + leg(Role::kRightHip, Role::kRightKnee, Role::kRightAnkle));
}

// The reference skeleton of the original system; rule constants are in metres for it (docs/method.md, Body scale).
inline constexpr double kReferenceBodyScale = 0.8314;

}  // namespace eemc
