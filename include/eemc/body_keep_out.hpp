#pragma once
// Keep-out volumes for the hands: the torso (a capsule from pelvis to neck) and the thighs (the convex
// hull of both hips and both knees, grown by a radius), sized as fractions of the body scale L. A wrist
// target inside one is moved to its surface before the arm is solved, so no edit pushes a hand into the
// body. Both volumes are convex: moving a point out of a convex volume is continuous, so a hand held
// off the thighs never jumps from one thigh to the other as they swing past each other (two separate
// thigh capsules meet in a crease in front of the hips, where the nearest surface flips sides).
//
// The radii hold a wrist centre a hand's thickness off a slim body (0.13 L = 10 cm from the spine line,
// 0.10 L = 8 cm from the thighs at the Bandai-Namco scale). Captured walks come closer at times (wrist
// centres on the Bandai-Namco walks: down to 0.10 L from the torso axis with the arms folded, 0.065 L
// from a thigh with the hands on it; neutral walks stay beyond 0.21 L and 0.09 L), so the solver never
// pushes deeper than the input wrist already was: an edit cannot bring a hand closer to the body than the
// capture did.
#include <algorithm>
#include <array>
#include <cmath>

#include <glm/geometric.hpp>

#include <eemc/math.hpp>

namespace eemc {

inline constexpr double kTorsoKeepOutRadius = 0.13;  // of L
inline constexpr double kThighKeepOutRadius = 0.10;  // of L

// A convex core (a segment: 2 points; a tetrahedron, possibly flat: 4 points) grown by `radius`.
struct KeepOutVolume {
  std::array<Vec3, 4> points{};
  int count = 2;
  double radius = 0.0;

  static KeepOutVolume capsule(const Vec3& a, const Vec3& b, double radius) { return {{a, b, a, b}, 2, radius}; }
  static KeepOutVolume hull(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double radius) { return {{a, b, c, d}, 4, radius}; }
};

namespace detail {

// The closest point of segment ab to p.
inline Vec3 closestOnSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  return len2 > 1e-24 ? a + std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) * ab : a;
}

// The closest point of triangle abc to p: inside the face, or on the nearest edge.
inline Vec3 closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = glm::cross(b - a, c - a);
  const double n2 = glm::dot(n, n);
  if (n2 > 1e-24) {
    const Vec3 q = p - (glm::dot(p - a, n) / n2) * n;  // p projected on the plane
    // Barycentric signs: q is inside when it lies left of every edge (with the face's winding).
    if (glm::dot(glm::cross(b - a, q - a), n) >= 0.0 && glm::dot(glm::cross(c - b, q - b), n) >= 0.0 &&
        glm::dot(glm::cross(a - c, q - c), n) >= 0.0)
      return q;
  }
  const Vec3 candidates[3] = {closestOnSegment(p, a, b), closestOnSegment(p, b, c), closestOnSegment(p, c, a)};
  Vec3 best = candidates[0];
  for (const Vec3& x : candidates)
    if (glm::dot(p - x, p - x) < glm::dot(p - best, p - best)) best = x;
  return best;
}

}  // namespace detail

// Where p sits relative to a volume's core: the core's closest point, and how deep inside the core p is
// (0 outside it; only a solid tetrahedron has an inside).
struct CoreContact {
  Vec3 closest{0.0};
  double distance = 0.0;  // from p to `closest`; negative: p inside the core, by this much
  Vec3 normal{0.0};       // unit, pointing from the core toward p (outward), when it has one
};

inline CoreContact coreContact(const Vec3& p, const KeepOutVolume& v) {
  CoreContact c;
  if (v.count == 2) {
    c.closest = detail::closestOnSegment(p, v.points[0], v.points[1]);
  } else {
    const auto& q = v.points;
    const int faces[4][4] = {{0, 1, 2, 3}, {0, 1, 3, 2}, {0, 2, 3, 1}, {1, 2, 3, 0}};  // three corners, then the one opposite
    double best = 1e300;
    bool inside = true;
    const double volume = std::abs(glm::dot(q[1] - q[0], glm::cross(q[2] - q[0], q[3] - q[0])));
    const double scale = std::max({glm::length(q[1] - q[0]), glm::length(q[2] - q[0]), glm::length(q[3] - q[0]), 1e-12});
    const bool solid = volume > 1e-6 * scale * scale * scale;
    Vec3 insideNormal(0.0);
    double insideDepth = 1e300;
    for (const auto& f : faces) {
      const Vec3 x = detail::closestOnTriangle(p, q[f[0]], q[f[1]], q[f[2]]);
      const double d2 = glm::dot(p - x, p - x);
      if (d2 < best) {
        best = d2;
        c.closest = x;
      }
      if (solid) {
        Vec3 n = glm::normalize(glm::cross(q[f[1]] - q[f[0]], q[f[2]] - q[f[0]]));
        if (glm::dot(n, q[f[3]] - q[f[0]]) > 0.0) n = -n;  // outward
        const double side = glm::dot(p - q[f[0]], n);
        if (side > 0.0) inside = false;
        else if (-side < insideDepth) { insideDepth = -side; insideNormal = n; }
      }
    }
    if (solid && inside) {
      c.distance = -insideDepth;
      c.normal = insideNormal;
      return c;
    }
  }
  const Vec3 d = p - c.closest;
  c.distance = glm::length(d);
  if (c.distance > 1e-12) c.normal = d / c.distance;
  return c;
}

// Distance from p to the volume's core (negative inside a solid core): p is inside the volume when this
// is below the radius.
inline double distanceToCore(const Vec3& p, const KeepOutVolume& v) { return coreContact(p, v).distance; }

// p moved out to the volume's surface when inside it (unchanged otherwise). A capsule pushes it
// straight away from its axis; a hull pushes it along the ray from the hull's centre through p. Both
// are continuous in p (the nearest way out of a solid hull is not: it flips between faces), so a target
// deep inside moves smoothly as the body moves. A point on the axis or at the centre leaves along
// `outward`.
inline Vec3 pushOutOfVolume(const Vec3& p, const KeepOutVolume& v, const Vec3& outward) {
  const CoreContact c = coreContact(p, v);
  if (c.distance >= v.radius) return p;
  if (v.count == 2) {
    const Vec3 n = glm::length(c.normal) > 0.0 ? c.normal : glm::normalize(outward);
    return c.closest + v.radius * n;
  }
  const Vec3 centre = 0.25 * (v.points[0] + v.points[1] + v.points[2] + v.points[3]);
  Vec3 ray = p - centre;
  if (glm::length(ray) < 1e-9) ray = outward;
  ray = glm::normalize(ray);
  // Distance to a convex core grows along a ray from inside it: bisect for the surface.
  double lo = glm::length(p - centre), hi = lo + 2.0 * v.radius;
  while (distanceToCore(centre + hi * ray, v) < v.radius) hi *= 2.0;
  for (int i = 0; i < 20; ++i) {
    const double mid = 0.5 * (lo + hi);
    (distanceToCore(centre + mid * ray, v) < v.radius ? lo : hi) = mid;
  }
  return centre + hi * ray;
}

// Pushes p out of every volume in turn; a few rounds settle the places where two overlap (the torso's
// bottom and the thighs' top). Returns how far p moved.
template <std::size_t N>
inline double keepOutOfVolumes(Vec3& p, const std::array<KeepOutVolume, N>& volumes, const Vec3& outward) {
  const Vec3 start = p;
  for (int round = 0; round < 4; ++round) {
    bool moved = false;
    for (const KeepOutVolume& v : volumes) {
      const Vec3 q = pushOutOfVolume(p, v, outward);
      if (q != p) { p = q; moved = true; }
    }
    if (!moved) break;
  }
  return glm::length(p - start);
}

// The same for a point that must also stay on a sphere (a hand at the arm's reach from the shoulder):
// pushed out, then back onto the sphere, a few rounds. Returns how far p moved.
template <std::size_t N>
inline double keepOutOfVolumesOnSphere(Vec3& p, const std::array<KeepOutVolume, N>& volumes, const Vec3& center, const Vec3& outward) {
  const Vec3 start = p;
  const double radius = glm::length(p - center);
  for (int round = 0; round < 6; ++round) {
    if (keepOutOfVolumes(p, volumes, outward) == 0.0) break;
    if (radius > 0.0 && round < 5) p = center + radius * glm::normalize(p - center);
  }
  return glm::length(p - start);
}

}  // namespace eemc
