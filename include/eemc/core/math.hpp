#pragma once
// Vector and rotation types used across EEMC (double precision: BVH round trips must hold 1e-6).
#include <cmath>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace eemc {

using Vec3 = glm::dvec3;
using Quat = glm::dquat;  // glm order: (w, x, y, z)

enum class Axis { kX, kY, kZ };

inline Vec3 axisVector(Axis a) {
  switch (a) {
    case Axis::kX:
      return {1, 0, 0};
    case Axis::kY:
      return {0, 1, 0};
    case Axis::kZ:
      return {0, 0, 1};
  }
  return {0, 1, 0};
}

inline bool isFinite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
inline bool isFinite(const Quat& q) { return std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z); }

inline Quat axisAngle(const Vec3& unitAxis, double radians) { return glm::angleAxis(radians, unitAxis); }

// The unit quaternion that turns by |v| radians about v (a rotation vector). Up to a quarter turn it
// takes no square root and no sin/cos: cos h and (sin h) / h (h = |v| / 2) as series in h^2, whose
// first omitted terms are below 1e-17 there. The IK turns every joint through one of these each
// iteration, where the library calls were a tenth of the work.
inline Quat quatFromRotationVector(const Vec3& v) {
  const double h2 = 0.25 * glm::dot(v, v);
  if (!(h2 <= 0.1542)) {  // (pi / 8)^2 = 0.15421
    const double angle = std::sqrt(4.0 * h2);
    return angle > 0.0 ? glm::angleAxis(angle, v / angle) : Quat(1, 0, 0, 0);
  }
  double c = 1.0 / 87178291200.0, s = 1.0 / 1307674368000.0;  // 1/14!, 1/15!
  c = c * -h2 + 1.0 / 479001600.0, s = s * -h2 + 1.0 / 6227020800.0;
  c = c * -h2 + 1.0 / 3628800.0, s = s * -h2 + 1.0 / 39916800.0;
  c = c * -h2 + 1.0 / 40320.0, s = s * -h2 + 1.0 / 362880.0;
  c = c * -h2 + 1.0 / 720.0, s = s * -h2 + 1.0 / 5040.0;
  c = c * -h2 + 1.0 / 24.0, s = s * -h2 + 1.0 / 120.0;
  c = c * -h2 + 0.5, s = s * -h2 + 1.0 / 6.0;
  c = c * -h2 + 1.0, s = s * -h2 + 1.0;
  const double k = 0.5 * s;
  return Quat(c, k * v.x, k * v.y, k * v.z);
}

// The rotation vector of the shortest turn taking direction u to direction v (any lengths; zero when
// either is zero or they are parallel).
inline Vec3 rotationVectorBetween(const Vec3& u, const Vec3& v) {
  const Vec3 axis = glm::cross(u, v);
  const double s = glm::length(axis);
  if (!(s > 1e-300)) return Vec3(0.0);
  return axis * (std::atan2(s, glm::dot(u, v)) / s);
}

// The rotation vector (axis times angle, angle in [0, pi]) of a unit quaternion; inverse of the above.
inline Vec3 rotationVectorOf(const Quat& q) {
  const Vec3 v(q.x, q.y, q.z);
  const double s = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
  if (s < 1e-300) return Vec3(0.0);
  // q and -q are the same rotation: take the one with w >= 0 so the angle is at most pi.
  const double angle = 2.0 * std::atan2(s, std::abs(q.w));
  return (q.w < 0.0 ? -angle : angle) / s * v;
}

inline constexpr double kPi = 3.14159265358979323846;
// Gravitational acceleration, m/s^2: standard gravity (9.80665) to three figures, the physics world's
// gravity and what body weights (M g) are counted in.
inline constexpr double kGravity = 9.81;
inline double degToRad(double d) { return d * (kPi / 180.0); }
inline double radToDeg(double r) { return r * (180.0 / kPi); }
// The angle between two directions in degrees, [0, 180]; atan2 keeps it accurate near 0 and 180.
inline double degreesBetween(const Vec3& a, const Vec3& b) { return radToDeg(std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b))); }

// Maps a skeleton's native frame (any up axis, any unit) to EEMC's canonical frame: Y up, metres.
// The map is a proper rotation (no mirroring) followed by a uniform scale.
struct CanonicalFrame {
  Axis up = Axis::kY;
  double metresPerUnit = 1.0;

  Vec3 toCanonical(const Vec3& p) const { return directionToCanonical(p) * metresPerUnit; }
  Vec3 fromCanonical(const Vec3& c) const { return directionFromCanonical(c / metresPerUnit); }
  // The rotation alone (an exact permutation with signs), for directions.
  Vec3 directionToCanonical(const Vec3& p) const {
    switch (up) {
      case Axis::kY:
        return p;
      case Axis::kZ:
        return Vec3(p.x, p.z, -p.y);  // rotate -90° about X
      case Axis::kX:
        return Vec3(-p.y, p.x, p.z);  // rotate +90° about Z
    }
    return p;
  }
  Vec3 directionFromCanonical(const Vec3& c) const {
    switch (up) {
      case Axis::kY:
        return c;
      case Axis::kZ:
        return Vec3(c.x, -c.z, c.y);
      case Axis::kX:
        return Vec3(c.y, -c.x, c.z);
    }
    return c;
  }
  // The same rotation as a quaternion, for converting orientations.
  Quat rotationToCanonical() const {
    switch (up) {
      case Axis::kY:
        return Quat(1, 0, 0, 0);
      case Axis::kZ:
        return axisAngle({1, 0, 0}, -kPi / 2);
      case Axis::kX:
        return axisAngle({0, 0, 1}, kPi / 2);
    }
    return Quat(1, 0, 0, 0);
  }
};

}  // namespace eemc
