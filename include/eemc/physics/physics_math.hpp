#pragma once
// Rotation helpers the physics headers share: conversions between EEMC's glm types and Bullet's, the
// quaternion log and exp (rotation vectors), the shortest rotation between two directions, the twist
// about an axis and the angle between two rotations. Internal to eemc::physics (namespace detail).
#include <algorithm>
#include <cmath>

#include <eemc/core/math.hpp>

#include <LinearMath/btQuaternion.h>
#include <LinearMath/btVector3.h>

namespace eemc::physics::detail {

inline btVector3 toBt(const Vec3& v) { return btVector3(btScalar(v.x), btScalar(v.y), btScalar(v.z)); }
inline btQuaternion toBt(const Quat& q) { return btQuaternion(btScalar(q.x), btScalar(q.y), btScalar(q.z), btScalar(q.w)); }
inline Vec3 fromBt(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
inline Quat fromBt(const btQuaternion& q) { return glm::normalize(Quat(q.w(), q.x(), q.y(), q.z())); }
// Rotation vector (axis * angle) of a unit quaternion, the shorter way round.
inline Vec3 logQuat(Quat q) {
  if (q.w < 0) q = -q;
  const Vec3 v(q.x, q.y, q.z);
  const double s = glm::length(v);
  if (s < 1e-12) return 2.0 * v;
  return v * (2.0 * std::atan2(s, q.w) / s);
}
// The unit quaternion of a rotation vector (inverse of logQuat).
inline Quat expQuat(const Vec3& r) {
  const double a = glm::length(r);
  if (a < 1e-12) return glm::normalize(Quat(1.0, 0.5 * r.x, 0.5 * r.y, 0.5 * r.z));
  return axisAngle(r / a, a);
}
// Rotation taking unit vector a onto unit vector b.
inline Quat rotationBetween(const Vec3& a, const Vec3& b) {
  const double c = glm::dot(a, b);
  if (c < -1.0 + 1e-9) {
    Vec3 axis = glm::cross(a, Vec3(1, 0, 0));
    if (glm::length(axis) < 1e-6) axis = glm::cross(a, Vec3(0, 1, 0));
    return axisAngle(glm::normalize(axis), kPi);
  }
  const Vec3 axis = glm::cross(a, b);
  return glm::normalize(Quat(1.0 + c, axis.x, axis.y, axis.z));
}
// Signed rotation angle of q about the unit axis (swing-twist decomposition).
inline double twistAngle(Quat q, const Vec3& axis) {
  const double p = q.x * axis.x + q.y * axis.y + q.z * axis.z;
  double a = 2.0 * std::atan2(p, q.w);
  if (a > kPi) a -= 2 * kPi;
  if (a < -kPi) a += 2 * kPi;
  return a;
}
// The angle of the rotation between two unit quaternions, [0, pi].
inline double rotationAngle(const Quat& a, const Quat& b) {
  const double d = std::min(1.0, std::abs(glm::dot(a, b)));
  return 2.0 * std::acos(d);
}

}  // namespace eemc::physics::detail
