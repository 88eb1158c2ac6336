#pragma once
// Synthetic role trajectories for the LMA tests: a rigid T-pose and a crude procedural gait whose
// limbs swing at different phases, so every feature varies over time.
#include <cmath>
#include <vector>

#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/math.hpp>

namespace lma_test {

using eemc::Role;
using eemc::Vec3;
using Frame = eemc::PerRole<Vec3>;

inline Vec3& at(Frame& p, Role r) { return p[static_cast<std::size_t>(r)]; }
inline const Vec3& at(const Frame& p, Role r) { return p[static_cast<std::size_t>(r)]; }

// A standing pose in canonical axes facing +z (right = −x, since forward × up = right), metres.
inline Frame standingPose() {
  Frame p;
  at(p, Role::kPelvis) = {0.0, 1.00, 0.0};
  at(p, Role::kChest) = {0.0, 1.35, 0.02};
  at(p, Role::kNeck) = {0.0, 1.55, 0.01};
  at(p, Role::kLeftHip) = {0.10, 0.95, 0.0};
  at(p, Role::kRightHip) = {-0.10, 0.95, 0.0};
  at(p, Role::kLeftKnee) = {0.11, 0.52, 0.03};
  at(p, Role::kRightKnee) = {-0.11, 0.52, 0.03};
  at(p, Role::kLeftAnkle) = {0.12, 0.09, -0.02};
  at(p, Role::kRightAnkle) = {-0.12, 0.09, -0.02};
  at(p, Role::kLeftShoulder) = {0.19, 1.48, 0.0};
  at(p, Role::kRightShoulder) = {-0.19, 1.48, 0.0};
  at(p, Role::kLeftElbow) = {0.24, 1.20, -0.02};
  at(p, Role::kRightElbow) = {-0.24, 1.20, -0.02};
  at(p, Role::kLeftWrist) = {0.26, 0.95, 0.04};
  at(p, Role::kRightWrist) = {-0.26, 0.95, 0.04};
  return p;
}

// Rest-pose body scale of standingPose(): mean |hip→knee| + |knee→ankle|.
inline double standingBodyScale() {
  const Frame p = standingPose();
  auto d = [&](Role a, Role b) { return std::sqrt([](Vec3 v) { return v.x * v.x + v.y * v.y + v.z * v.z; }(at(p, a) - at(p, b))); };
  return 0.5 * (d(Role::kLeftHip, Role::kLeftKnee) + d(Role::kLeftKnee, Role::kLeftAnkle) + d(Role::kRightHip, Role::kRightKnee) +
                d(Role::kRightKnee, Role::kRightAnkle));
}

// Procedural gait at time t (s), walking along +z at 1.3 m/s, then rotated by `yaw` about up.
inline Frame gait(double t) {
  Frame p = standingPose();
  const double w = 2.0 * eemc::kPi * 0.9;  // stride frequency
  const double s = std::sin(w * t), c = std::cos(w * t);
  at(p, Role::kLeftAnkle) += Vec3(0.0, 0.08 * std::max(0.0, s), 0.35 * s);
  at(p, Role::kRightAnkle) += Vec3(0.0, 0.08 * std::max(0.0, -s), -0.35 * s);
  at(p, Role::kLeftKnee) += Vec3(0.0, 0.03 * std::max(0.0, s), 0.2 * s);
  at(p, Role::kRightKnee) += Vec3(0.0, 0.03 * std::max(0.0, -s), -0.2 * s);
  at(p, Role::kLeftWrist) += Vec3(0.03 * c, 0.05 * c * c, -0.25 * s);
  at(p, Role::kRightWrist) += Vec3(-0.03 * c, 0.05 * s * s, 0.25 * s);
  at(p, Role::kLeftElbow) += Vec3(0.0, 0.02 * c, -0.1 * s);
  at(p, Role::kRightElbow) += Vec3(0.0, 0.02 * s, 0.1 * s);
  at(p, Role::kNeck) += Vec3(0.02 * s, 0.0, 0.03 * c);
  // Pelvis sway twists the hips a little, so the heading frame turns over the gait.
  const double twist = 0.15 * s;
  for (Role r : {Role::kLeftHip, Role::kRightHip}) {
    Vec3& v = at(p, r);
    const double x = v.x, z = v.z;
    v.x = std::cos(twist) * x + std::sin(twist) * z;
    v.z = -std::sin(twist) * x + std::cos(twist) * z;
  }
  const Vec3 root(0.0, 0.03 * std::cos(2 * w * t), 1.3 * t);
  for (auto& v : p) v += root;
  return p;
}

inline Frame transformed(const Frame& p, double yaw, const Vec3& offset, double scale) {
  const eemc::Quat q = eemc::axisAngle({0, 1, 0}, yaw);
  Frame out;
  for (std::size_t r = 0; r < p.size(); ++r) out[r] = q * (p[r] * scale) + offset;
  return out;
}

inline std::vector<Frame> gaitClip(std::size_t frames, double dt) {
  std::vector<Frame> out;
  for (std::size_t i = 0; i < frames; ++i) out.push_back(gait(static_cast<double>(i) * dt));
  return out;
}

}  // namespace lma_test
