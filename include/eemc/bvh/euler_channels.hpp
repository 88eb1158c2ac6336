#pragma once
// BVH rotation channels compose in the order listed: "Zrotation Xrotation Yrotation" means
// R = Rz * Rx * Ry (docs/method.md, Skeleton and roles). This header converts between channel angles and quaternions.
#include <algorithm>
#include <array>
#include <cmath>
#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

#include <eemc/core/math.hpp>

namespace eemc {

// Composes rotations about the given axes (0 = X, 1 = Y, 2 = Z) in order, angles in degrees.
inline Quat composeEulerDegrees(std::span<const int> axes, std::span<const double> degrees) {
  Quat q(1, 0, 0, 0);
  for (std::size_t i = 0; i < axes.size(); ++i) {
    Vec3 axis(0.0);
    axis[axes[i]] = 1.0;
    q = q * axisAngle(axis, degToRad(degrees[i]));
  }
  return q;
}

// Inverse of composeEulerDegrees for three distinct axes. The middle angle lies in [-90°, 90°],
// the outer ones in (-180°, 180°]; at gimbal lock the last angle is set to zero.
inline std::array<double, 3> decomposeEulerDegrees(const Quat& q, const std::array<int, 3>& axes) {
  const glm::dmat3 m = glm::mat3_cast(glm::normalize(q));
  auto at = [&](int row, int col) { return m[col][row]; };  // glm is column-major
  const int i = axes[0], j = axes[1], k = axes[2];
  // (i, j, k) is an even permutation of (0, 1, 2) exactly when j follows i cyclically.
  const double sign = ((i + 1) % 3 == j) ? 1.0 : -1.0;
  const double sb = std::clamp(sign * at(i, k), -1.0, 1.0);
  double a, b = std::asin(sb), c;
  if (std::abs(sb) < 1.0 - 1e-12) {
    a = std::atan2(-sign * at(j, k), at(k, k));
    c = std::atan2(-sign * at(i, j), at(i, i));
  } else {
    c = 0.0;
    a = std::atan2(sign * at(k, j), at(j, j));
  }
  return {radToDeg(a), radToDeg(b), radToDeg(c)};
}

}  // namespace eemc
