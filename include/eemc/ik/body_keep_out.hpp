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

#include <eemc/core/math.hpp>

namespace eemc {

inline constexpr double kTorsoKeepOutRadius = 0.13;  // of L
inline constexpr double kThighKeepOutRadius = 0.10;  // of L

// A convex core (a segment: 2 points; a tetrahedron, possibly flat: 4 points) grown by `radius`. The
// factories precompute what every query needs (faces, their normals, whether the hull has an inside).
struct KeepOutVolume {
  struct Face {
    int a = 0, b = 0, c = 0;  // corners, wound so that `normal` points out of the hull
    Vec3 normal{0.0};         // (b - a) x (c - a): not unit
    Vec3 unitNormal{0.0};
  };
  std::array<Vec3, 4> points{};
  int count = 2;
  double radius = 0.0;
  std::array<Face, 4> faces{};
  bool solid = false;  // a tetrahedron with volume: points can be inside the core
  Vec3 centre{0.0};
  double reach = 0.0;  // farthest core point from `centre`: beyond reach + radius a point is outside

  static KeepOutVolume capsule(const Vec3& a, const Vec3& b, double radius) {
    KeepOutVolume v;
    v.points = {a, b, a, b};
    v.count = 2;
    v.radius = radius;
    v.centre = 0.5 * (a + b);
    v.reach = 0.5 * glm::length(b - a);
    return v;
  }
  static KeepOutVolume hull(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double radius) {
    KeepOutVolume v;
    v.points = {a, b, c, d};
    v.count = 4;
    v.radius = radius;
    v.centre = 0.25 * (a + b + c + d);
    for (const Vec3& q : v.points) v.reach = std::max(v.reach, glm::length(q - v.centre));
    const int corners[4][4] = {{0, 1, 2, 3}, {0, 1, 3, 2}, {0, 2, 3, 1}, {1, 2, 3, 0}};  // three corners, then the one opposite
    const double volume = std::abs(glm::dot(b - a, glm::cross(c - a, d - a)));
    const double scale = std::max({glm::length(b - a), glm::length(c - a), glm::length(d - a), 1e-12});
    v.solid = volume > 1e-6 * scale * scale * scale;
    const auto pt = [&v](int i) -> const Vec3& { return v.points[static_cast<std::size_t>(i)]; };
    for (int f = 0; f < 4; ++f) {
      Face face{corners[f][0], corners[f][1], corners[f][2]};
      face.normal = glm::cross(pt(face.b) - pt(face.a), pt(face.c) - pt(face.a));
      if (glm::dot(face.normal, pt(corners[f][3]) - pt(face.a)) > 0.0) {
        std::swap(face.b, face.c);
        face.normal = -face.normal;
      }
      const double len = glm::length(face.normal);
      face.unitNormal = len > 1e-300 ? face.normal / len : Vec3(0.0);
      v.faces[static_cast<std::size_t>(f)] = face;
    }
    return v;
  }
};

namespace detail {

// The closest point of segment ab to p.
inline Vec3 closestOnSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  return len2 > 1e-24 ? a + std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) * ab : a;
}

// The closest point of triangle abc to p, by the region p projects into: a corner, an edge, or the
// face. Each region is decided by the signs of dot products of p's offsets with the edges (the
// barycentric coordinates unnormalised), so no square root and no cross product.
inline Vec3 closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Vec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  const Vec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double sum = va + vb + vc;
  if (!(sum > 1e-300)) {  // a degenerate (flat) triangle has no face region: its nearest edge
    const Vec3 e[3] = {closestOnSegment(p, a, b), closestOnSegment(p, b, c), closestOnSegment(p, c, a)};
    Vec3 best = e[0];
    for (const Vec3& x : e)
      if (glm::dot(p - x, p - x) < glm::dot(p - best, p - best)) best = x;
    return best;
  }
  return a + (vb / sum) * ab + (vc / sum) * ac;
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
    const auto q = [&v](int i) -> const Vec3& { return v.points[static_cast<std::size_t>(i)]; };
    double best = 1e300, insideDepth = 1e300;
    bool inside = v.solid;
    Vec3 insideNormal(0.0);
    for (const KeepOutVolume::Face& f : v.faces) {
      const Vec3 x = detail::closestOnTriangle(p, q(f.a), q(f.b), q(f.c));
      const double d2 = glm::dot(p - x, p - x);
      if (d2 < best) {
        best = d2;
        c.closest = x;
      }
      if (v.solid) {
        const double side = glm::dot(p - q(f.a), f.unitNormal);
        if (side > 0.0)
          inside = false;
        else if (-side < insideDepth) {
          insideDepth = -side;
          insideNormal = f.unitNormal;
        }
      }
    }
    if (inside) {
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

// The hands' two keep-out volumes of one pose (canonical positions; radii as fractions of the body
// scale L, 0 for none): the torso, and the thighs down to kThighKeepOutLength of the way to the knees
// (the swing of the knees themselves would push a hand held against them faster than the hand swings).
inline constexpr double kThighKeepOutLength = 0.4;
inline std::array<KeepOutVolume, 2> bodyKeepOutVolumes(const Vec3& pelvis, const Vec3& neck, const Vec3& leftHip, const Vec3& rightHip,
                                                       const Vec3& leftKnee, const Vec3& rightKnee, double bodyScale,
                                                       double torsoRadius = kTorsoKeepOutRadius, double thighRadius = kThighKeepOutRadius) {
  const double k = kThighKeepOutLength;
  return {KeepOutVolume::capsule(pelvis, neck, torsoRadius * bodyScale),
          KeepOutVolume::hull(leftHip, rightHip, leftHip + k * (leftKnee - leftHip), rightHip + k * (rightKnee - rightHip), thighRadius * bodyScale)};
}

// Whether p is certainly outside the volume (a cheap bound, before any exact query).
inline bool clearlyOutside(const Vec3& p, const KeepOutVolume& v) {
  const double bound = v.reach + v.radius;
  return glm::dot(p - v.centre, p - v.centre) > bound * bound;
}

// Distance from p to the volume's core (negative inside a solid core): p is inside the volume when this
// is below the radius.
inline double distanceToCore(const Vec3& p, const KeepOutVolume& v) { return coreContact(p, v).distance; }

// min(cap, distanceToCore(p, v)), cheaply when p is far away.
inline double distanceToCoreCapped(const Vec3& p, const KeepOutVolume& v, double cap) {
  const double bound = v.reach + cap;
  if (glm::dot(p - v.centre, p - v.centre) > bound * bound) return cap;
  return std::min(cap, distanceToCore(p, v));
}

// p moved out to the volume's surface when inside it (unchanged otherwise). A capsule pushes it
// straight away from its axis; a hull pushes it along the ray from the hull's centre through p. Both
// are continuous in p (the nearest way out of a solid hull is not: it flips between faces), so a target
// deep inside moves smoothly as the body moves. A point on the axis or at the centre leaves along
// `outward`.
inline Vec3 pushOutOfVolume(const Vec3& p, const KeepOutVolume& v, const Vec3& outward) {
  if (!(v.radius > 0.0) || clearlyOutside(p, v)) return p;  // a zero radius turns the volume off
  CoreContact c = coreContact(p, v);
  if (c.distance >= v.radius) return p;
  if (v.count == 2) {
    const Vec3 n = glm::length(c.normal) > 0.0 ? c.normal : glm::normalize(outward);
    return c.closest + v.radius * n;
  }
  const Vec3& centre = v.centre;
  Vec3 ray = p - centre;
  if (glm::length(ray) < 1e-9) ray = outward;
  ray = glm::normalize(ray);
  // The signed distance to a convex core is convex and increasing along a ray from inside it, so
  // Newton's method from p overshoots once and then comes down onto the surface from outside: stop
  // there within a micrometre per metre of radius.
  double t = glm::length(p - centre);
  for (int i = 0; i < 8; ++i) {
    if (i > 0) c = coreContact(centre + t * ray, v);
    const double f = c.distance - v.radius;
    if (f >= 0.0 && f < 1e-6 * v.radius) break;
    const double slope = std::max(0.05, glm::length(c.normal) > 0.0 ? glm::dot(ray, c.normal) : 1.0);
    t -= f / slope;
  }
  return centre + t * ray;
}

// Pushes p out of every volume in turn until none holds it (where two overlap, the torso's bottom and
// the thighs' top, a push out of one can land in the other; a volume that just pushed p need not be
// asked again until another has moved it). Returns how far p moved.
template <std::size_t N>
inline double keepOutOfVolumes(Vec3& p, const std::array<KeepOutVolume, N>& volumes, const Vec3& outward) {
  const Vec3 start = p;
  std::size_t lastMover = N, checkedSince = 0;
  for (std::size_t i = 0; checkedSince < N && i < 4 * N; ++i) {
    const std::size_t k = i % N;
    ++checkedSince;
    if (k == lastMover) continue;
    const Vec3 q = pushOutOfVolume(p, volumes[k], outward);
    if (q != p) {
      p = q;
      lastMover = k;
      checkedSince = 1;
    }
  }
  return glm::length(p - start);
}

// The same for a point that must also stay on a sphere (a hand at the arm's reach from the shoulder):
// pushed out, then back onto the sphere, a few rounds. Returns how far p moved.
template <std::size_t N>
inline double keepOutOfVolumesOnSphere(Vec3& p, const std::array<KeepOutVolume, N>& volumes, const Vec3& center, const Vec3& outward) {
  const Vec3 start = p;
  const double radius = glm::length(p - center);
  // Alternate until a push moves p by less than a thousandth of the radius (half a millimetre for an
  // arm). Where the sphere meets a volume at a shallow angle the rounds converge slowly: after eight,
  // p is outside the volumes and within about a centimetre of the sphere.
  for (int round = 0; round < 8; ++round) {
    if (keepOutOfVolumes(p, volumes, outward) < 1e-3 * radius) break;
    if (radius > 0.0 && round < 7) p = center + radius * glm::normalize(p - center);
  }
  return glm::length(p - start);
}

}  // namespace eemc
