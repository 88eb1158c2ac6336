#pragma once
// The six heuristic rules (docs/method.md, Heuristic rules). Each is a small pure function of the unmodified frame's role
// positions in the heading frame (lateral, up, forward; metres, pelvis at the origin), its
// coefficient, the target PAD and the body-size factor s = L / 0.8314. Only g3's second step reads
// the first step's result.
#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include <eemc/core/heading_frame.hpp>
#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/math.hpp>
#include <eemc/core/pad.hpp>
#include <eemc/edit/rule_coefficients.hpp>

namespace eemc {

// Targets for one frame, in the heading frame of the unmodified pose.
struct RuleTargets {
  Vec3 pelvis{0.0};
  Vec3 neck{0.0};
  Vec3 wrist[2]{};  // [0] left, [1] right
  Vec3 elbow[2]{};
  Vec3 ankle[2]{};
  double neckPitch = 0.0;  // radians about the lateral axis, relative to the rest pose; positive looks up
};

namespace rules {

inline Vec3 unitOr(const Vec3& v, const Vec3& fallback) {
  const double n = glm::length(v);
  return n > 1e-12 ? v / n : fallback;
}

// g1: raise or lower the pelvis; the legs are re-solved by IK with the feet kept in place.
inline Vec3 pelvisHeight(const Vec3& pelvis, double c1, double s) { return pelvis + Vec3(0.0, 0.08 * s * (c1 - 1.0), 0.0); }

// g2: move the neck base (top of the chest) by bending the chest. The original used k = 1.5 when
// |delta| < 0.1 under P < 0, D > 0, a jump; a single k keeps the rule continuous.
inline Vec3 neckBase(const Vec3& neck, double c2, const Pad& pad, double s) {
  const double delta = c2 - 1.0;
  Vec3 out = neck;
  if (pad.p < 0.0 && pad.d > 0.0) {
    const double k = 0.12;
    out.z += k * s * delta;
    out.y -= k * s * delta;
  } else {
    const double k = delta > 0.0 ? 0.025 : (pad.a > 0.0 && pad.d < 0.0 ? 0.25 : 0.1);
    out.z -= k * s * delta;
    out.y += k * s * delta;
  }
  return out;
}

// g3 step 1: push the wrist away from (or pull it toward) the pelvis.
inline Vec3 wristFromHips(const Vec3& wrist, const Vec3& pelvis, double c3a, double s) {
  return wrist + 0.5 * s * (c3a - 1.0) * unitOr(wrist - pelvis, Vec3(0, -1, 0));
}

// g3 step 2: move the step-1 wrist relative to a point in front of the neck.
inline Vec3 wristToChest(const Vec3& w1, const Vec3& neck, double c3b, const Pad& pad, double s) {
  const Vec3 h = neck + Vec3(0.0, 0.0, 0.4 * s);
  const Vec3 v = unitOr(h - w1, Vec3(0, 0, 1));
  const double amount = 0.5 * s * (c3b - 1.0);
  if (pad.a < 0.0 && pad.d < 0.0) return w1 + amount * Vec3(-v.x, v.y, -v.z);
  return w1 - amount * v;
}

// g4: elbows out from the pelvis, then kept at least 0.15 s from the body's mid-plane.
inline Vec3 elbow(const Vec3& elbowPos, const Vec3& pelvis, double c4, double s, bool left) {
  Vec3 e = elbowPos + 0.5 * s * (c4 - 1.0) * unitOr(elbowPos - pelvis, Vec3(0, -1, 0));
  const double minLat = 0.15 * s;
  const double side = left ? -1.0 : 1.0;  // lateral axis points to the character's right
  if (std::abs(e.x - pelvis.x) < minLat) e.x = pelvis.x + side * minLat;
  return e;
}

// g5: widen or narrow the stance along the horizontal line between the ankles.
inline void feet(Vec3& leftAnkle, Vec3& rightAnkle, double c5, double s) {
  const double c = std::clamp(c5, 0.5, 1.5);
  const Vec3 lr = leftAnkle - rightAnkle;
  const Vec3 d = unitOr(Vec3(lr.x, 0.0, lr.z), Vec3(-1, 0, 0));
  leftAnkle += 0.2 * s * (c - 1.0) * d;
  rightAnkle -= 0.2 * s * (c - 1.0) * d;
}

// g6: absolute neck pitch from the coefficient and pleasure; aroused characters never hang the head.
inline double neckPitch(double c6, const Pad& pad) {
  double pitch = 1.5 * (c6 - 1.0) + 0.5 * pad.p;
  if (pad.a > 0.0) pitch = std::max(pitch, -0.1);
  return std::clamp(pitch, -kPi / 3.0, kPi / 12.0);
}

}  // namespace rules

// All six rules for one frame. `roles` are heading-frame positions of the unmodified pose.
inline RuleTargets applyHeuristicRules(const PerRole<Vec3>& roles, const RuleCoefficients& c, const Pad& pad, double s) {
  using R = Role;
  RuleTargets t;
  const Vec3& pelvis = roles[index(R::kPelvis)];
  t.pelvis = rules::pelvisHeight(pelvis, c[0], s);
  t.neck = rules::neckBase(roles[index(R::kNeck)], c[1], pad, s);
  const Role wrists[2] = {R::kLeftWrist, R::kRightWrist};
  const Role elbows[2] = {R::kLeftElbow, R::kRightElbow};
  for (int side = 0; side < 2; ++side) {
    const Vec3 w1 = rules::wristFromHips(roles[index(wrists[side])], pelvis, c[2], s);
    t.wrist[side] = rules::wristToChest(w1, roles[index(R::kNeck)], c[3], pad, s);
    t.elbow[side] = rules::elbow(roles[index(elbows[side])], pelvis, c[4], s, side == 0);
  }
  t.ankle[0] = roles[index(R::kLeftAnkle)];
  t.ankle[1] = roles[index(R::kRightAnkle)];
  rules::feet(t.ankle[0], t.ankle[1], c[5], s);
  t.neckPitch = rules::neckPitch(c[6], pad);
  return t;
}

}  // namespace eemc
