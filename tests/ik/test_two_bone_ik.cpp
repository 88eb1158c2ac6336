// The analytic two-bone solve (two_bone_ik.hpp) on its own: reach, bend plane, hinge twist, soft reach,
// weight, and degenerate limbs.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include <eemc/ik/two_bone_ik.hpp>

using namespace eemc;

namespace {

// A bent limb along -Y (a hanging arm): start at the origin, elbow bent backwards (-Z) by `flexion`.
struct Limb {
  Vec3 start{0.0}, mid{0.0}, end{0.0};
};
Limb bentLimb(double upper, double lower, double flexion) {
  Limb l;
  l.mid = Vec3(0.0, -upper, 0.0);
  l.end = l.mid + lower * Vec3(0.0, -std::cos(flexion), std::sin(flexion));  // forearm forward: the elbow points back
  return l;
}

// Where a result puts the limb's joints, rebuilt from its rotations alone.
Limb applied(const Limb& l, const TwoBoneIkResult& r) {
  Limb out;
  out.start = l.start;
  out.mid = l.start + r.startDelta * (l.mid - l.start);
  out.end = out.mid + r.midDelta * (r.startDelta * (l.end - l.mid));
  return out;
}

double flexionOf(const Limb& l) { return std::acos(std::clamp(glm::dot(glm::normalize(l.mid - l.start), glm::normalize(l.end - l.mid)), -1.0, 1.0)); }

}  // namespace

TEST_CASE("Two-bone IK: the current end as target and the current middle joint as pole change nothing", "[ik][twobone]") {
  const Limb l = bentLimb(0.3, 0.25, degToRad(35.0));
  TwoBoneIkInput in;
  in.start = l.start, in.mid = l.mid, in.end = l.end;
  in.target = l.end;
  in.pole = l.mid;
  in.bendHint = Vec3(0, 0, -1);
  in.hingeAxis = glm::normalize(glm::cross(l.mid - l.start, l.end - l.mid));
  const TwoBoneIkResult r = solveTwoBoneIk(in);
  CHECK(std::abs(std::abs(r.startDelta.w) - 1.0) < 1e-12);
  CHECK(std::abs(std::abs(r.midDelta.w) - 1.0) < 1e-12);
  CHECK(r.shortfall < 1e-12);
}

TEST_CASE("Two-bone IK: reachable targets are met, bone lengths kept, the elbow in the pole's plane", "[ik][twobone]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  const Limb l = bentLimb(0.3, 0.25, degToRad(20.0));
  int checked = 0;
  for (int i = 0; i < 2000 && checked < 200; ++i) {
    Vec3 target(u(rng), u(rng), u(rng));
    const double d = glm::length(target);
    if (d < 0.15 || d > 0.5) continue;  // well inside reach (0.05 .. 0.55, soft beyond 0.5225)
    const Vec3 pole = 0.3 * glm::normalize(Vec3(u(rng), u(rng), u(rng)));
    TwoBoneIkInput in;
    in.start = l.start, in.mid = l.mid, in.end = l.end;
    in.target = target;
    in.pole = pole;
    const TwoBoneIkResult r = solveTwoBoneIk(in);
    const Limb out = applied(l, r);
    INFO("target " << target.x << " " << target.y << " " << target.z);
    CHECK(glm::length(out.end - target) < 1e-9);
    CHECK(r.shortfall < 1e-9);
    CHECK(glm::length(out.mid - r.mid) < 1e-12);
    CHECK(glm::length(out.mid - out.start) == Approx(0.3).epsilon(1e-12));
    CHECK(glm::length(out.end - out.mid) == Approx(0.25).epsilon(1e-12));
    // The middle joint lies in the plane of start, target and pole, on the pole's side of the line.
    const Vec3 axis = glm::normalize(target - l.start);
    const Vec3 poleSide = pole - glm::dot(pole, axis) * axis;
    const Vec3 midSide = out.mid - glm::dot(out.mid, axis) * axis;
    if (glm::length(poleSide) > 0.05 && glm::length(midSide) > 1e-6) {
      CHECK(glm::dot(glm::normalize(poleSide), glm::normalize(midSide)) == Approx(1.0).margin(1e-9));
    }
    ++checked;
  }
  CHECK(checked == 200);
}

TEST_CASE("Two-bone IK: out of reach the limb stops softly short, never past straight or past its fold limit", "[ik][twobone]") {
  const Limb l = bentLimb(0.3, 0.25, degToRad(60.0));
  TwoBoneIkInput in;
  in.start = l.start, in.mid = l.mid, in.end = l.end;
  in.pole = l.mid;
  TwoBoneIkSettings s;
  s.softReach = 0.05;
  s.softFromCurrent = false;
  double previousReach = 0.0;
  for (double d : {0.50, 0.52, 0.54, 0.55, 0.60, 1.0, 10.0}) {
    in.target = Vec3(0.0, -d, 0.0);
    const TwoBoneIkResult r = solveTwoBoneIk(in, s);
    const Limb out = applied(l, r);
    const double reach = glm::length(out.end - out.start);
    INFO("target distance " << d);
    CHECK(reach <= 0.55 + 1e-12);   // never beyond straight
    CHECK(reach >= previousReach);  // farther targets reach no less
    CHECK(r.shortfall == Approx(d - reach).margin(1e-9));
    if (d <= 0.5225)
      CHECK(reach == Approx(d).margin(1e-9));  // exact up to the soft zone
    else
      CHECK(reach < d);
    previousReach = reach;
  }
  // Too close: folded no more than maxFlexion (150 degrees).
  in.target = Vec3(0.0, -0.01, 0.0);
  const Limb folded = applied(l, solveTwoBoneIk(in, s));
  CHECK(flexionOf(folded) <= degToRad(150.0) + 1e-9);
}

TEST_CASE("Two-bone IK: the soft zone starts at the limb's own extension when it is already nearly straight", "[ik][twobone]") {
  const Limb l = bentLimb(0.3, 0.25, degToRad(8.0));  // extension 0.5487 of 0.55: inside a 5 % soft zone
  TwoBoneIkInput in;
  in.start = l.start, in.mid = l.mid, in.end = l.end;
  in.pole = l.mid;
  in.target = l.end;
  TwoBoneIkSettings s;  // softFromCurrent by default
  CHECK(solveTwoBoneIk(in, s).shortfall < 1e-12);
  s.softFromCurrent = false;  // the plain soft zone would pull it in
  CHECK(solveTwoBoneIk(in, s).shortfall > 1e-4);
  // exactReach overrides what "current" means (a caller that moved the start joint first).
  in.exactReach = glm::length(l.end - l.start);
  in.start = Vec3(0.0, 0.001, 0.0);
  in.target = l.end;
  s.softFromCurrent = true;
  CHECK(solveTwoBoneIk(in, s).shortfall < 1e-3);
}

TEST_CASE("Two-bone IK: with a hinge axis the limb bends about it; the pole turns the plane by maxTwist at most", "[ik][twobone]") {
  const Limb l = bentLimb(0.3, 0.25, degToRad(40.0));
  const Vec3 hinge = glm::normalize(glm::cross(l.mid - l.start, l.end - l.mid));  // the elbow's own axis (-X here)
  TwoBoneIkInput in;
  in.start = l.start, in.mid = l.mid, in.end = l.end;
  in.hingeAxis = hinge;
  // Target straight below, closer (more bend); the pole asks for the elbow out to the side (+X), 90
  // degrees from where the hinge bends it (back, -Z).
  in.target = Vec3(0.0, -0.40, 0.0);
  in.pole = Vec3(0.3, -0.2, 0.0);
  TwoBoneIkSettings s;
  s.maxTwist = degToRad(30.0);
  const TwoBoneIkResult r = solveTwoBoneIk(in, s);
  const Limb out = applied(l, r);
  CHECK(glm::length(out.end - in.target) < 1e-9);
  // The bend plane turned 30 degrees from "back" toward "out": the elbow's offset from the line.
  const Vec3 side = out.mid - glm::dot(out.mid, Vec3(0, -1, 0)) * Vec3(0, -1, 0);
  CHECK(radToDeg(std::atan2(side.x, -side.z)) == Approx(30.0).margin(1e-6));
  // And the start joint twisted with it: the hinge, carried by the start joint's rotation, is the
  // new bend's axis (so the middle joint only flexed about its own axis).
  const Vec3 carried = r.startDelta * hinge;
  const Vec3 bendAxis = glm::normalize(glm::cross(out.mid - out.start, out.end - out.mid));
  CHECK(glm::dot(carried, bendAxis) == Approx(1.0).margin(1e-9));
  // Without the hinge, the pole alone decides: the elbow goes all the way out.
  in.hingeAxis = Vec3(0.0);
  const Limb free = applied(l, solveTwoBoneIk(in, s));
  const Vec3 freeSide = free.mid - glm::dot(free.mid, Vec3(0, -1, 0)) * Vec3(0, -1, 0);
  CHECK(radToDeg(std::atan2(freeSide.x, -freeSide.z)) == Approx(90.0).margin(1e-6));
  // A pole asking for the opposite bend (in front) does not flip the elbow: it bends about its hinge.
  in.hingeAxis = hinge;
  in.pole = Vec3(0.0, -0.2, 0.3);
  const Limb opposite = applied(l, solveTwoBoneIk(in, s));
  CHECK(opposite.mid.z < -1e-3);
}

TEST_CASE("Two-bone IK: a straight limb bends toward the hint where the pole is on its line", "[ik][twobone]") {
  const Limb l = bentLimb(0.4, 0.4, 0.0);  // straight, along -Y
  TwoBoneIkInput in;
  in.start = l.start, in.mid = l.mid, in.end = l.end;
  in.pole = l.mid;                    // on the line: no plane
  in.bendHint = Vec3(0.0, 0.0, 1.0);  // the toes point forward: a knee bends forward
  in.target = Vec3(0.0, -0.7, 0.0);
  const Limb out = applied(l, solveTwoBoneIk(in));
  CHECK(glm::length(out.end - in.target) < 1e-9);
  CHECK(out.mid.z > 0.05);
}

TEST_CASE("Two-bone IK: weight blends the turns with the input; degenerate limbs are left alone", "[ik][twobone]") {
  const Limb l = bentLimb(0.3, 0.25, degToRad(30.0));
  TwoBoneIkInput in;
  in.start = l.start, in.mid = l.mid, in.end = l.end;
  in.pole = l.mid;
  in.target = Vec3(0.2, -0.3, 0.1);
  const TwoBoneIkResult full = solveTwoBoneIk(in);
  in.weight = 0.0;
  const TwoBoneIkResult none = solveTwoBoneIk(in);
  CHECK(none.startDelta == Quat(1, 0, 0, 0));
  CHECK(none.midDelta == Quat(1, 0, 0, 0));
  in.weight = 0.5;
  const TwoBoneIkResult half = solveTwoBoneIk(in);
  auto angle = [](const Quat& q) { return 2.0 * std::acos(std::min(1.0, std::abs(q.w))); };
  CHECK(angle(half.startDelta) == Approx(0.5 * angle(full.startDelta)).margin(1e-9));
  // A zero-length bone or a target on the start joint: no rotation, the miss reported.
  TwoBoneIkInput degenerate = in;
  degenerate.weight = 1.0;
  degenerate.mid = degenerate.start;
  const TwoBoneIkResult r = solveTwoBoneIk(degenerate);
  CHECK(r.startDelta == Quat(1, 0, 0, 0));
  CHECK(r.shortfall == Approx(glm::length(in.target - in.end)));
  degenerate = in;
  degenerate.weight = 1.0;
  degenerate.target = degenerate.start;
  CHECK(solveTwoBoneIk(degenerate).startDelta == Quat(1, 0, 0, 0));
}

TEST_CASE("Two-bone IK: swingBetween is the smallest rotation, also for opposite directions", "[ik][twobone]") {
  const Vec3 a = glm::normalize(Vec3(1, 2, 3)), b = glm::normalize(Vec3(-2, 1, 0.5));
  const Quat q = swingBetween(a, b);
  CHECK(glm::length(q * a - b) < 1e-12);
  const Vec3 axis = glm::normalize(Vec3(q.x, q.y, q.z));
  CHECK(std::abs(glm::dot(axis, a)) < 1e-12);  // no twist about a: the axis is perpendicular
  const Quat half = swingBetween(a, -a, Vec3(0, 0, 1));
  CHECK(glm::length(half * a + a) < 1e-12);
  // applyWorldRotationDelta: the joint's world rotation turns by exactly the delta.
  const Quat parent = glm::normalize(Quat(0.9, 0.1, -0.3, 0.2)), local = glm::normalize(Quat(0.7, 0.5, 0.1, -0.2));
  const Quat delta = axisAngle(glm::normalize(Vec3(0.3, -1, 0.2)), 0.4);
  const Quat turned = applyWorldRotationDelta(local, parent, delta);
  const Quat world = parent * turned, expected = delta * parent * local;
  CHECK(std::abs(std::abs(glm::dot(world, expected)) - 1.0) < 1e-12);
}
