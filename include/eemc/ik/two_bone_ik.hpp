#pragma once
// Analytic two-bone IK (hip-knee-ankle, shoulder-elbow-wrist), usable on its own: give it the three
// joint positions of a limb, a target for the end and a pole for the middle joint, and it returns the
// two world-space rotations that put the limb there. Positions may be in any frame and unit, as long
// as all of them share it; the rotations are deltas in that frame, applied on the left of the start
// joint's and then the middle joint's world rotations (applyWorldRotationDelta turns them into local
// rotations). The start joint takes the smallest swing that moves the middle joint into place; given the
// middle joint's hinge axis it also twists, just enough for the joint to bend about that axis into the
// pole's plane (so an elbow never bends sideways); the end bone then turns about the hinge onto the target.
#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include <eemc/core/math.hpp>

namespace eemc {

struct TwoBoneIkSettings {
  // Reach softens over this last fraction of full extension: a limb slows into straightness instead of
  // snapping, and a target moving about near full reach moves the joint smoothly.
  double softReach = 0.05;
  // Never soften below the limb's current extension, so an unchanged target is met exactly (a nearly
  // straight limb then has a narrower soft zone). Off, the soft zone is always softReach wide; then
  // blend with the input (TwoBoneIkInput::weight) where the result must start from the input.
  bool softFromCurrent = true;
  // Most flexion the middle joint may reach (interior angle pi - maxFlexion), unless the input is already
  // more folded.
  double maxFlexion = degToRad(150.0);
  // Most the pole may turn the middle joint's bend plane away from where its hinge axis bends it (the
  // start joint twisting along): an elbow target beside the arm turns the elbow out this far at most.
  double maxTwist = degToRad(30.0);
  // Every field, for the identity of a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.softReach, s.softFromCurrent, s.maxFlexion, s.maxTwist);
  }
};

struct TwoBoneIkResult {
  Quat startDelta{1, 0, 0, 0};  // world-space, left-multiplied onto the start joint's world rotation
  Quat midDelta{1, 0, 0, 0};    // world-space, left-multiplied onto the middle joint's world rotation after startDelta
  Vec3 mid{0.0}, end{0.0};      // where the middle and end joints are afterwards
  double shortfall = 0.0;       // distance left between end and target (out of reach, or folded past maxFlexion)
};

// The smallest rotation turning direction `from` onto `to` (both non-zero). For opposite directions any
// perpendicular axis serves; `fallbackAxis` (perpendicular to `from`) picks it.
inline Quat swingBetween(const Vec3& from, const Vec3& to, const Vec3& fallbackAxis = Vec3(1, 0, 0)) {
  const Vec3 a = glm::normalize(from), b = glm::normalize(to);
  const double c = glm::dot(a, b);
  if (c < -1.0 + 1e-12) {
    Vec3 axis = fallbackAxis - glm::dot(fallbackAxis, a) * a;
    if (glm::dot(axis, axis) < 1e-20) axis = std::abs(a.x) < 0.9 ? glm::cross(a, Vec3(1, 0, 0)) : glm::cross(a, Vec3(0, 1, 0));
    return axisAngle(glm::normalize(axis), kPi);
  }
  // Half-way quaternion: (1 + c, a x b) normalised, exact and cheap.
  const Vec3 axis = glm::cross(a, b);
  return glm::normalize(Quat(1.0 + c, axis.x, axis.y, axis.z));
}

// A joint's new local rotation when its world rotation is turned by `worldDelta` (in the same frame as
// `parentWorld`): local' = parentWorld^-1 * worldDelta * parentWorld * local.
inline Quat applyWorldRotationDelta(const Quat& local, const Quat& parentWorld, const Quat& worldDelta) {
  return glm::normalize(glm::conjugate(parentWorld) * worldDelta * parentWorld * local);
}

// The reach after softening: up to `softStart` the target distance itself, beyond it an exponential
// approach to `fullReach` (continuous, with a continuous first derivative).
inline double softenedReach(double distance, double softStart, double fullReach) {
  if (distance <= softStart) return distance;
  const double span = fullReach - softStart;
  if (span <= 0.0) return fullReach;
  return softStart + span * (1.0 - std::exp(-(distance - softStart) / span));
}

// How far from the start joint the limb's end gets toward a target `distance` away: the distance
// itself down to the most folded reach (maxFlexion, or the current one if more folded) and up to the
// soft zone, then an exponential approach to full extension.
inline double twoBoneReach(double upper, double lower, double current, double distance, const TwoBoneIkSettings& settings) {
  const double full = upper + lower;
  const double softStart =
      std::min(full, settings.softFromCurrent ? std::max((1.0 - settings.softReach) * full, current) : (1.0 - settings.softReach) * full);
  const double interiorMin = kPi - settings.maxFlexion;
  const double foldedReach = std::sqrt(std::max(0.0, upper * upper + lower * lower - 2.0 * upper * lower * std::cos(interiorMin)));
  const double minReach = std::min(std::max(foldedReach, std::abs(upper - lower)), current);
  return std::clamp(softenedReach(distance, softStart, full), minReach, full);
}

// The point the limb's end reaches when asked for `target` (on the line from start to target).
inline Vec3 reachableTarget(const Vec3& start, const Vec3& mid, const Vec3& end, const Vec3& target, const TwoBoneIkSettings& settings) {
  const Vec3 toTarget = target - start;
  const double d = glm::length(toTarget);
  if (!(d > 1e-12)) return target;
  const double reach = twoBoneReach(glm::length(mid - start), glm::length(end - mid), glm::length(end - start), d, settings);
  return start + (reach / d) * toTarget;
}

// One limb to solve. Positions share one frame and unit; so do the directions.
struct TwoBoneIkInput {
  Vec3 start{0.0}, mid{0.0}, end{0.0};  // the joints where they are now
  Vec3 target{0.0};                     // where the end joint should go
  Vec3 pole{0.0};                       // a point the middle joint bends toward
  // A direction to bend toward where the pole says too little (zero: none), e.g. the toes for a knee.
  Vec3 bendHint{0.0};
  // The middle joint's flexion axis now: the direction cross(mid - start, end - mid) takes when the joint
  // bends (for a bent limb, that cross product itself). Its length (at most 1) says how sure it is; zero
  // when unknown. With it the start joint also twists, so that the joint bends about its own axis into
  // the pole's plane (a knee or an elbow is a hinge); without it the start joint keeps its twist.
  Vec3 hingeAxis{0.0};
  double weight = 1.0;  // [0, 1]: blends the result with the input (0 leaves it)
  // The start-to-end distance the limb always reaches exactly, even in the soft zone (softFromCurrent).
  // Negative: its current one. A caller that moved the start joint first (a lowered pelvis) passes
  // the limb's extension from before that move.
  double exactReach = -1.0;
};

inline double smoothStep(double edge0, double edge1, double x) {
  const double t = std::clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

namespace detail {

// x less its component along the unit direction u.
inline Vec3 offLine(const Vec3& x, const Vec3& u) { return x - glm::dot(x, u) * u; }

// How sure the input is of the middle joint's hinge axis: its length, at most 1.
inline double hingeSureness(const TwoBoneIkInput& in) { return std::min(1.0, glm::length(in.hingeAxis)); }

struct PoleBend {
  Vec3 normal{0.0};       // unit, perpendicular to the start->target line: toward where the middle joint bends
  double poleOffset = 0;  // how far the pole leaves that line
};

// Bend plane: toward the pole's offset from the start->target line (u: its unit direction). A pole
// (nearly) on that line says little about the plane, so bendHint makes up what the pole lacks: its
// weight is how much farther the new middle joint leaves the line than the pole does (`needed`; none
// when the pole is bent at least as much, so an unchanged limb is reproduced exactly).
inline PoleBend poleBendPlane(const TwoBoneIkInput& in, const Vec3& u, double needed, double full) {
  Vec3 v = offLine(in.pole - in.start, u);
  const double bentBy = glm::length(v);
  const Vec3 hint = offLine(in.bendHint, u);
  const double hintLen = glm::length(hint);
  if (needed > bentBy && hintLen > 1e-12) v += ((needed - bentBy) / hintLen) * hint;
  if (glm::length(v) < 1e-9 * full) v = offLine(in.mid - in.start, u);
  if (glm::length(v) < 1e-9 * full) v = std::abs(u.x) < 0.9 ? glm::cross(u, Vec3(1, 0, 0)) : glm::cross(u, Vec3(0, 1, 0));
  return {glm::normalize(v), bentBy};
}

// A hinge bends in the plane its axis allows: the pole may turn that plane (the start joint twisting
// with it) by at most maxTwist, and not at all when it asks for the opposite bend (a half turn either
// way would be ambiguous). Without a known axis the pole (and the hint) alone decide. Returns the
// bend plane's unit direction.
inline Vec3 hingeBendPlane(const TwoBoneIkInput& in, const Vec3& u, const PoleBend& pole, double full, const TwoBoneIkSettings& settings) {
  const Vec3 v = pole.normal;
  const double sure = hingeSureness(in);
  const double cosMaxTwist = std::cos(settings.maxTwist);
  const Vec3 hingeNow = offLine(in.hingeAxis, u);
  if (!(sure > 0.0 && glm::length(hingeNow) > 1e-12)) return v;
  const Vec3 natural = glm::normalize(glm::cross(u, hingeNow));
  // A pole close to the limb's line is a weak (and noisy) say about the plane: it turns it less.
  const double poleSay = smoothStep(0.01 * full, 0.05 * full, pole.poleOffset);
  Vec3 allowed = v;  // a clear pole within maxTwist of the hinge's own plane: no turn to limit
  if (!(poleSay >= 1.0 && glm::dot(natural, v) >= cosMaxTwist)) {
    const double angle = std::atan2(glm::dot(glm::cross(natural, v), u), glm::dot(natural, v));
    const double say = (1.0 - smoothStep(degToRad(150.0), kPi, std::abs(angle))) * poleSay;
    const double turn = std::clamp(angle, -settings.maxTwist, settings.maxTwist) * say;
    allowed = glm::normalize(std::cos(turn) * natural + std::sin(turn) * glm::cross(u, natural));
  }
  return glm::normalize(sure * allowed + (1.0 - sure) * v);
}

// Twists the start joint (startDelta: its swing so far) about its new direction, toward newMid, so the
// middle joint's own axis lies along the new bend plane's normal, cross(v, u) (at most the plane's
// turn above; straight or not, so the twist does not follow the flexion).
inline Quat twistOntoBendPlane(Quat startDelta, const TwoBoneIkInput& in, const Vec3& newMid, const Vec3& v, const Vec3& u,
                               const TwoBoneIkSettings& settings) {
  const double sure = hingeSureness(in);
  if (!(sure > 0.0)) return startDelta;
  const double cosMaxTwist = std::cos(settings.maxTwist);
  const Vec3 along = glm::normalize(newMid - in.start);
  Vec3 hinge = startDelta * in.hingeAxis;
  hinge -= glm::dot(hinge, along) * along;
  Vec3 wanted = glm::cross(v, u);
  wanted -= glm::dot(wanted, along) * along;
  const double hingeLen = glm::length(hinge), wantedLen = glm::length(wanted);
  if (!(hingeLen > 1e-12 && wantedLen > 1e-12)) return startDelta;
  if (sure >= 1.0 && glm::dot(hinge, wanted) >= cosMaxTwist * hingeLen * wantedLen) {
    // Within the limit and sure: the smallest rotation between the two (both across `along`) is
    // the twist itself, with no angle to compute.
    return glm::normalize(swingBetween(hinge, wanted, along) * startDelta);
  }
  const double angle = std::atan2(glm::dot(glm::cross(hinge, wanted), along), glm::dot(hinge, wanted));
  const double twist = std::clamp(angle, -settings.maxTwist, settings.maxTwist) * sure;
  return glm::normalize(axisAngle(along, twist) * startDelta);
}

}  // namespace detail

inline TwoBoneIkResult solveTwoBoneIk(const TwoBoneIkInput& in, const TwoBoneIkSettings& settings = {}) {
  TwoBoneIkResult r;
  r.mid = in.mid;
  r.end = in.end;
  const Vec3 &start = in.start, &mid = in.mid, &end = in.end;
  const double a = glm::length(mid - start), b = glm::length(end - mid);
  const Vec3 toTarget = in.target - start;
  const double d = glm::length(toTarget);
  if (!(a > 1e-12 && b > 1e-12) || !(d > 1e-12) || !(in.weight > 0.0)) {
    r.shortfall = glm::length(in.target - end);
    return r;
  }
  const double full = a + b;
  const double reach = twoBoneReach(a, b, in.exactReach >= 0.0 ? in.exactReach : glm::length(end - start), d, settings);
  const Vec3 u = toTarget / d;

  const double cosAlpha = std::clamp((a * a + reach * reach - b * b) / (2.0 * a * reach), -1.0, 1.0);
  const double sinAlpha = std::sqrt(std::max(0.0, 1.0 - cosAlpha * cosAlpha));
  const Vec3 v = detail::hingeBendPlane(in, u, detail::poleBendPlane(in, u, a * sinAlpha, full), full, settings);

  const Vec3 newMid = start + a * (cosAlpha * u + sinAlpha * v);
  const Vec3 newEnd = start + reach * u;
  Quat startDelta = detail::twistOntoBendPlane(swingBetween(mid - start, newMid - start, v), in, newMid, v, u, settings);
  const Vec3 endAfterStart = start + startDelta * (end - start);
  Quat midDelta = swingBetween(endAfterStart - newMid, newEnd - newMid, glm::cross(u, v));
  if (in.weight < 1.0) {
    startDelta = glm::normalize(glm::slerp(Quat(1, 0, 0, 0), startDelta, in.weight));
    midDelta = glm::normalize(glm::slerp(Quat(1, 0, 0, 0), midDelta, in.weight));
  }
  r.startDelta = startDelta;
  r.midDelta = midDelta;
  r.mid = start + startDelta * (mid - start);
  r.end = r.mid + midDelta * (startDelta * (end - mid));
  r.shortfall = glm::length(in.target - r.end);
  return r;
}

}  // namespace eemc
