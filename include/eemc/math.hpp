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
    case Axis::kX: return {1, 0, 0};
    case Axis::kY: return {0, 1, 0};
    case Axis::kZ: return {0, 0, 1};
  }
  return {0, 1, 0};
}

inline bool isFinite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
inline bool isFinite(const Quat& q) {
  return std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
}

inline Quat axisAngle(const Vec3& unitAxis, double radians) { return glm::angleAxis(radians, unitAxis); }

inline constexpr double kPi = 3.14159265358979323846;
inline double degToRad(double d) { return d * (kPi / 180.0); }
inline double radToDeg(double r) { return r * (180.0 / kPi); }

// Maps a skeleton's native frame (any up axis, any unit) to EEMC's canonical frame: Y up, metres.
// The map is a proper rotation (no mirroring) followed by a uniform scale.
struct CanonicalFrame {
  Axis up = Axis::kY;
  double metresPerUnit = 1.0;

  Vec3 toCanonical(const Vec3& p) const {
    switch (up) {
      case Axis::kY: return p * metresPerUnit;
      case Axis::kZ: return Vec3(p.x, p.z, -p.y) * metresPerUnit;   // rotate -90° about X
      case Axis::kX: return Vec3(-p.y, p.x, p.z) * metresPerUnit;   // rotate +90° about Z
    }
    return p * metresPerUnit;
  }
  Vec3 fromCanonical(const Vec3& c) const {
    const Vec3 p = c / metresPerUnit;
    switch (up) {
      case Axis::kY: return p;
      case Axis::kZ: return Vec3(p.x, -p.z, p.y);
      case Axis::kX: return Vec3(p.y, -p.x, p.z);
    }
    return p;
  }
  // The same rotation as a quaternion, for converting orientations.
  Quat rotationToCanonical() const {
    switch (up) {
      case Axis::kY: return Quat(1, 0, 0, 0);
      case Axis::kZ: return axisAngle({1, 0, 0}, -kPi / 2);
      case Axis::kX: return axisAngle({0, 0, 1}, kPi / 2);
    }
    return Quat(1, 0, 0, 0);
  }
};

}  // namespace eemc
