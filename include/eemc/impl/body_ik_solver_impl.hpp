#pragma once
// Bodies of BodyIkSolver (body_ik_solver.hpp).
#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

namespace eemc {

namespace detail {

inline constexpr double kHingeTrustSeconds = 1.0 / 3.0;
inline constexpr double kPelvisReleaseSeconds = 0.1;

inline double rotationAngle(const Quat& a, const Quat& b) {
  const double d = std::abs(a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z);
  return 2.0 * std::acos(std::min(1.0, d));
}

// Turns `rotation` (a joint's local rotation) so that its twist about `axis` (unit, in the joint's parent
// frame) becomes `angle`, keeping the swing; `weight` < 1 moves that fraction of the way.
inline Quat withTwistAngle(const Quat& rotation, const Vec3& axis, double angle, double weight) {
  const Quat q = glm::normalize(rotation);
  const double along = q.x * axis.x + q.y * axis.y + q.z * axis.z;
  Quat twist(q.w, along * axis.x, along * axis.y, along * axis.z);
  const double len = std::sqrt(twist.w * twist.w + along * along);
  twist = len > 1e-12 ? Quat(twist.w / len, twist.x / len, twist.y / len, twist.z / len) : Quat(1, 0, 0, 0);
  const Quat swing = glm::conjugate(twist) * q;
  const Quat target = glm::normalize(axisAngle(axis, angle) * swing);
  return weight >= 1.0 ? target : glm::normalize(glm::slerp(q, target, std::clamp(weight, 0.0, 1.0)));
}

// Flexion of a limb (0 straight) and whether it bends to the same side as `reference` (a bend normal).
inline double limbFlexion(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u = b - a, v = c - b;
  const double nu = glm::length(u), nv = glm::length(v);
  if (nu < 1e-12 || nv < 1e-12) return 0.0;
  return std::acos(std::clamp(glm::dot(u, v) / (nu * nv), -1.0, 1.0));
}

}  // namespace detail

template <HumanoidSkeleton S>
Result<BodyIkSolver<S>> BodyIkSolver<S>::create(const S& skeleton, BodyIkSettings settings) {
  using T = SkeletonTraits<S>;
  if (auto st = validateRoles(skeleton); !st) return st.error();
  auto bad = [](const char* field, const std::string& rule, double v) {
    return makeError(ErrorCode::kInvalidArgument, std::string("BodyIkSettings::") + field + " must be " + rule + ", got " + std::to_string(v));
  };
  for (const auto* limb : {&settings.arms, &settings.legs}) {
    const char* name = limb == &settings.arms ? "arms" : "legs";
    if (!(limb->softReach >= 0.0 && limb->softReach < 1.0)) return bad((std::string(name) + ".softReach").c_str(), "in [0, 1)", limb->softReach);
    if (!(limb->maxFlexion > 0.0 && limb->maxFlexion <= kPi)) return bad((std::string(name) + ".maxFlexion").c_str(), "in (0, pi]", limb->maxFlexion);
  }
  if (!(settings.torsoKeepOut >= 0.0 && settings.torsoKeepOut <= 1.0)) return bad("torsoKeepOut", "in [0, 1]", settings.torsoKeepOut);
  if (!(settings.thighKeepOut >= 0.0 && settings.thighKeepOut <= 1.0)) return bad("thighKeepOut", "in [0, 1]", settings.thighKeepOut);
  if (!(settings.maxExtraTurnSpeed >= 0.0 && std::isfinite(settings.maxExtraTurnSpeed)))
    return bad("maxExtraTurnSpeed", "finite and >= 0", settings.maxExtraTurnSpeed);

  BodyIkSolver solver;
  solver.settings_ = settings;
  solver.frame_ = canonicalFrameOf(skeleton);
  solver.toCanonical_ = solver.frame_.rotationToCanonical();
  solver.jointCount_ = T::jointCount(skeleton);
  solver.bodyScale_ = bodyScaleOf(skeleton);
  if (!(solver.bodyScale_ > 1e-6) || !std::isfinite(solver.bodyScale_))
    return makeError(ErrorCode::kValidationError, "IK: leg length (body scale L) is zero or not finite");
  solver.parents_.resize(static_cast<std::size_t>(solver.jointCount_));
  for (int j = 0; j < solver.jointCount_; ++j) solver.parents_[static_cast<std::size_t>(j)] = T::parent(skeleton, j);
  auto role = [&](Role r) { return T::roleJoint(skeleton, r); };
  solver.pelvis_ = role(Role::kPelvis);
  solver.neck_ = role(Role::kNeck);
  auto spine = JacobianIkSolver<S>::create(skeleton, solver.pelvis_, solver.neck_, settings.spine);
  if (!spine) return Error{spine.error().code, "IK spine (pelvis to neck): " + spine.error().message};
  solver.spine_ = std::move(spine).value();

  auto isAncestor = [&](int a, int j) {
    for (int p = T::parent(skeleton, j); p >= 0; p = T::parent(skeleton, p)) if (p == a) return true;
    return false;
  };
  const Role limbRoles[4][3] = {{Role::kLeftShoulder, Role::kLeftElbow, Role::kLeftWrist},
                                {Role::kRightShoulder, Role::kRightElbow, Role::kRightWrist},
                                {Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle},
                                {Role::kRightHip, Role::kRightKnee, Role::kRightAnkle}};
  for (int l = 0; l < 4; ++l) {
    Limb limb;
    limb.start = role(limbRoles[l][0]), limb.mid = role(limbRoles[l][1]), limb.end = role(limbRoles[l][2]);
    if (!isAncestor(limb.start, limb.mid) || !isAncestor(limb.mid, limb.end))
      return makeError(ErrorCode::kValidationError, std::string("IK: ") + std::string(roleName(limbRoles[l][0])) + ", " +
                                                        std::string(roleName(limbRoles[l][1])) + " and " + std::string(roleName(limbRoles[l][2])) +
                                                        " are not one chain");
    for (int spineJoint : solver.spine_.chain())
      if (spineJoint == limb.start || spineJoint == limb.mid || isAncestor(limb.start, spineJoint))
        return makeError(ErrorCode::kValidationError, std::string("IK: the ") + std::string(roleName(limbRoles[l][0])) +
                                                          " chain and the spine (pelvis to neck) share joints");
    for (int j = limb.end; j != limb.start; j = T::parent(skeleton, j)) limb.path.push_back(j);
    limb.path.push_back(limb.start);
    std::reverse(limb.path.begin(), limb.path.end());
    if (l >= 2)
      for (int j = 0; j < solver.jointCount_; ++j)
        if (T::parent(skeleton, j) == limb.end) { limb.toe = j; break; }
    (l < 2 ? solver.arms_[l] : solver.legs_[l - 2]) = limb;
  }
  return solver;
}

template <HumanoidSkeleton S>
BodyIkReport BodyIkSolver<S>::solve(std::span<Vec3> translations, std::span<Quat> rotations, const BodyIkTargets& targets,
                                    const HeadingFrame& heading, double dt, BodyIkContext& ctx) const {
  BodyIkReport report;
  const std::size_t n = static_cast<std::size_t>(jointCount_);
  if (!ctx.fits(n, spine_.chain().size())) ctx.prepare(*this);
  if (!(dt > 0.0)) ctx.reset();
  std::copy(rotations.begin(), rotations.begin() + static_cast<std::ptrdiff_t>(n), ctx.input.begin());
  const Quat toNative = glm::conjugate(toCanonical_);
  const bool yUp = frame_.up == Axis::kY;  // canonical and native directions agree: nothing to convert
  auto nativeDelta = [&](const Quat& canonicalDelta) { return yUp ? canonicalDelta : Quat(toNative * canonicalDelta * toCanonical_); };
  auto fk = [&] {
    for (std::size_t j = 0; j < n; ++j) {
      const int p = parents_[j];
      if (p < 0) {
        ctx.worldPos[j] = translations[j];
        ctx.worldRot[j] = rotations[j];
      } else {
        ctx.worldPos[j] = ctx.worldPos[static_cast<std::size_t>(p)] + ctx.worldRot[static_cast<std::size_t>(p)] * translations[j];
        ctx.worldRot[j] = ctx.worldRot[static_cast<std::size_t>(p)] * rotations[j];
      }
    }
  };
  auto at = [&](int j) { return frame_.toCanonical(ctx.worldPos[static_cast<std::size_t>(j)]); };
  auto miss = [&](double shortfall, double error) {
    if (shortfall > 1e-6) {
      ++report.unreachable;
      report.maxShortfall = std::max(report.maxShortfall, shortfall);
    } else {
      report.maxError = std::max(report.maxError, error);
    }
  };

  // The input as it is: feet orientations, and how close each wrist already is to the body.
  fk();
  const double L = bodyScale_;
  std::array<Quat, 2> footWorld{};
  std::array<double, 2> legExtension{};  // hip to ankle, as the input has it
  for (int side = 0; side < 2; ++side) {
    footWorld[side] = ctx.worldRot[static_cast<std::size_t>(legs_[side].end)];
    legExtension[side] = glm::length(at(legs_[side].end) - at(legs_[side].start));
  }
  auto bodyVolumes = [&](const Vec3& leftKnee, const Vec3& rightKnee) {
    return std::array<KeepOutVolume, 2>{KeepOutVolume::capsule(at(pelvis_), at(neck_), settings_.torsoKeepOut * L),
                                        KeepOutVolume::hull(at(legs_[0].start), at(legs_[1].start), leftKnee, rightKnee, settings_.thighKeepOut * L)};
  };
  std::array<std::array<double, 2>, 2> inputDepth{};  // per wrist and volume: how close the input wrist is to the core
  {
    const auto volumes = bodyVolumes(at(legs_[0].mid), at(legs_[1].mid));
    for (int side = 0; side < 2; ++side)
      for (std::size_t c = 0; c < 2; ++c) inputDepth[side][c] = distanceToCoreCapped(at(arms_[side].end), volumes[c], volumes[c].radius);
  }

  // 1. Pelvis: never so high that a leg cannot reach its ankle target (not beyond the soft reach, or the
  // input's own extension where that is longer), lowered where a target is farther (a longer stride).
  Vec3 shift = targets.pelvis - at(pelvis_);
  {
    double highest = shift.y;
    for (int side = 0; side < 2; ++side) {
      const Limb& leg = legs_[side];
      const Vec3 hip = at(leg.start), knee = at(leg.mid), ankle = at(leg.end);
      const double full = glm::length(knee - hip) + glm::length(ankle - knee);
      const double allowed = std::max(legExtension[side], (1.0 - settings_.legs.softReach) * full);
      // The hip at height offset y is in reach when (w.y + y)^2 + |w_horizontal|^2 <= allowed^2.
      const Vec3 w = hip + Vec3(shift.x, 0.0, shift.z) - targets.ankle[side];
      highest = std::min(highest, -w.y + std::sqrt(std::max(0.0, allowed * allowed - w.x * w.x - w.z * w.z)));
    }
    if (shift.y > 0.0 && highest < shift.y) {  // a raise the legs cannot follow
      ++report.unreachable;
      report.maxShortfall = std::max(report.maxShortfall, shift.y - std::max(0.0, highest));
    }
    // The drop below the rule's height comes at once (the feet must reach) but goes slowly: when the leg
    // that needed it lifts off, the pelvis rises over a tenth of a second instead of popping up.
    const double needed = std::max(0.0, shift.y - highest);
    const double easing = ctx.hasHistory ? 1.0 - std::exp(-dt / detail::kPelvisReleaseSeconds) : 1.0;
    ctx.pelvisDrop = std::max(needed, ctx.pelvisDrop - easing * (ctx.pelvisDrop - needed));
    shift.y -= ctx.pelvisDrop;
  }
  {
    const Vec3 native = frame_.directionFromCanonical(shift) / frame_.metresPerUnit;
    const int parent = parents_[static_cast<std::size_t>(pelvis_)];
    translations[pelvis_] += parent >= 0 ? glm::conjugate(ctx.worldRot[static_cast<std::size_t>(parent)]) * native : native;
  }

  // 2. Spine to the neck target, from the pelvis' (shifted) world transform.
  {
    const int parent = parents_[static_cast<std::size_t>(pelvis_)];
    const Quat parentRot = parent >= 0 ? ctx.worldRot[static_cast<std::size_t>(parent)] : Quat(1, 0, 0, 0);
    const Vec3 parentPos = parent >= 0 ? ctx.worldPos[static_cast<std::size_t>(parent)] : Vec3(0.0);
    const Vec3 pelvisPos = parent >= 0 ? parentPos + parentRot * translations[pelvis_] : translations[pelvis_];
    const Quat pelvisRot = parentRot * rotations[pelvis_];
    const JacobianIkReport spine = spine_.solve(translations, rotations, pelvisPos, pelvisRot, targets.neck, ctx.spineChange);
    report.spineIterations = spine.iterations;
    report.spineConverged = spine.converged;
    miss(spine.pulledIn, spine.error);
  }

  // 3. Neck pitch, about the heading frame's lateral axis in the neck's parent frame.
  fk();
  if (targets.neckPitchWeight > 0.0) {
    const Quat parentWorld = ctx.worldRot[static_cast<std::size_t>(parents_[static_cast<std::size_t>(neck_)])];
    const Vec3 axis = glm::normalize(glm::conjugate(parentWorld) * frame_.directionFromCanonical(heading.right));
    rotations[neck_] = detail::withTwistAngle(rotations[neck_], axis, targets.neckPitch, targets.neckPitchWeight);
  }

  // Applies a two-bone result (world deltas, canonical frame) to the limb's start and middle joints and
  // returns the world rotation the end joint's parent has afterwards (joints between the three keep
  // their local rotations, so they turn with the joint above them).
  auto applyLimb = [&](const Limb& limb, const TwoBoneIkResult& r) {
    const Quat startDelta = nativeDelta(r.startDelta), midDelta = nativeDelta(r.midDelta);
    auto parentWorld = [&](int j) { return ctx.worldRot[static_cast<std::size_t>(parents_[static_cast<std::size_t>(j)])]; };
    rotations[limb.start] = applyWorldRotationDelta(rotations[limb.start], parentWorld(limb.start), startDelta);
    rotations[limb.mid] = applyWorldRotationDelta(rotations[limb.mid], startDelta * parentWorld(limb.mid), midDelta);
    miss(r.shortfall > 1e-6 ? r.shortfall : 0.0, r.shortfall);
    return Quat(midDelta * startDelta * parentWorld(limb.end));
  };
  // The middle joint's hinge axis (canonical, world) from the input limb: its own bend where it is bent,
  // the last bent frame's axis (carried in the upper segment's frame) where it is straight.
  auto hingeOf = [&](int limbIndex, const Limb& limb) {
    const Vec3 s0 = at(limb.start), m0 = at(limb.mid), e0 = at(limb.end);
    const double flexion = detail::limbFlexion(s0, m0, e0);
    const Quat& upper = ctx.worldRot[static_cast<std::size_t>(limb.start)];
    const auto i = static_cast<std::size_t>(limbIndex);
    Vec3 now = glm::cross(m0 - s0, e0 - m0);
    const double len = glm::length(now);
    const double bent = smoothStep(degToRad(5.0), degToRad(15.0), flexion);
    if (len > 1e-12) {
      now /= len;
      if (bent >= 1.0) {
        ctx.hingeLocal[i] = glm::conjugate(upper) * frame_.directionFromCanonical(now);
        ctx.hingeKnown[i] = true;
      }
    }
    // A newly learnt axis takes over gradually: the bend plane and the twist then ease in instead of
    // jumping on the first bent frame.
    // (On a first frame there is nothing to be continuous with: a known axis is trusted at once.)
    if (ctx.hingeKnown[i])
      ctx.hingeTrust[i] = ctx.hasHistory ? std::min(1.0, ctx.hingeTrust[i] + dt / detail::kHingeTrustSeconds) : 1.0;
    const Vec3 remembered = ctx.hingeKnown[i] ? frame_.directionToCanonical(upper * ctx.hingeLocal[i]) : Vec3(0.0);
    return ctx.hingeTrust[i] * (len > 1e-12 ? bent * now + (1.0 - bent) * remembered : remembered);
  };
  // A limb folded past its limit (or past the input's own fold, where that is more): compared as
  // cosines of the flexion, so no acos.
  auto cosFlexion = [](const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 u = b - a, v = c - b;
    const double nu = glm::length(u), nv = glm::length(v);
    return nu > 1e-12 && nv > 1e-12 ? glm::dot(u, v) / (nu * nv) : 1.0;
  };
  auto flexionCheck = [&](const Vec3& a, const Vec3& b, const Vec3& c, double maxFlexion, const Vec3& a0, const Vec3& b0, const Vec3& c0) {
    const double limit = std::min(std::cos(maxFlexion), cosFlexion(a0, b0, c0));
    if (cosFlexion(a, b, c) < limit - 1e-9) ++report.hingeViolations;
  };

  // Continuity: each joint's turn since the last frame limited to the input's own turn plus a margin;
  // returns whether it cut any.
  const bool limiting = ctx.hasHistory && settings_.maxExtraTurnSpeed > 0.0;
  const double margin = settings_.maxExtraTurnSpeed * dt;
  const double cosHalfMargin = std::cos(0.5 * margin);
  auto limitTurn = [&](int joint) {
    if (!limiting) return false;
    const auto j = static_cast<std::size_t>(joint);
    // Most joints turn by less than the margin alone: |dot| >= cos(margin / 2) says so without an acos.
    const Quat& a = ctx.previousOutput[j];
    const Quat& b = rotations[joint];
    if (std::abs(a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z) >= cosHalfMargin) return false;
    const double inputTurn = detail::rotationAngle(ctx.previousInput[j], ctx.input[j]);
    if (detail::rotationAngle(ctx.previousOutput[j], rotations[j]) <= inputTurn + margin) return false;
    // Where the last output goes if it turns as the input did; from there, at most `margin` toward the solve.
    const Quat follow = glm::normalize(ctx.previousOutput[j] * (glm::conjugate(ctx.previousInput[j]) * ctx.input[j]));
    const double gap = detail::rotationAngle(follow, rotations[j]);
    if (gap <= margin) return false;
    rotations[joint] = glm::normalize(glm::slerp(follow, rotations[joint], margin / gap));
    ++report.rateLimited;
    return true;
  };
  auto limitLimb = [&](const Limb& limb) {
    bool cut = false;
    for (int j : {limb.start, limb.mid, limb.end}) cut |= limitTurn(j);
    return cut;
  };
  bool spineCut = limitTurn(neck_);
  for (int j : spine_.chain()) spineCut |= limitTurn(j);
  if (spineCut) fk();

  // 4. Legs: knees toward the input's own knees, hinted by the toes; feet keep their world orientation.
  bool legsCut = false;
  std::array<Vec3, 2> knees{};
  for (int side = 0; side < 2; ++side) {
    const Limb& leg = legs_[side];
    const Vec3 hip = at(leg.start), knee = at(leg.mid), ankle = at(leg.end);
    Vec3 hint = heading.forward;
    if (leg.toe >= 0) {
      Vec3 toes = at(leg.toe) - ankle;
      toes.y = 0.0;
      if (glm::length(toes) > 1e-3 * L) hint = toes;
    }
    TwoBoneIkInput limbIn;
    limbIn.start = hip, limbIn.mid = knee, limbIn.end = ankle;
    limbIn.target = targets.ankle[side];
    limbIn.pole = knee;
    limbIn.bendHint = hint;
    limbIn.hingeAxis = hingeOf(2 + side, leg);
    limbIn.exactReach = legExtension[side];
    const TwoBoneIkResult r = solveTwoBoneIk(limbIn, settings_.legs);
    const Quat ankleParent = applyLimb(leg, r);
    rotations[leg.end] = glm::normalize(glm::conjugate(ankleParent) * footWorld[side]);
    flexionCheck(hip, r.mid, r.end, settings_.legs.maxFlexion, hip, knee, ankle);
    knees[side] = r.mid;
    legsCut |= limitLimb(leg);
  }
  if (legsCut) {  // the continuity limit moved a knee from where the solve put it
    fk();
    for (int side = 0; side < 2; ++side) knees[side] = at(legs_[side].mid);
  }

  // 5 and 6. Arms: wrist targets held out of the body (never deeper than the input wrist was), then solved.
  // Where the continuity limit would hold a hand inside the body, the hand wins: the arm is solved again
  // without the limit.
  const auto volumes = bodyVolumes(knees[0], knees[1]);
  std::array<std::array<KeepOutVolume, 2>, 2> held{};
  auto solveArm = [&](int side, bool limit) {
    const Limb& arm = arms_[side];
    const Vec3 shoulder = at(arm.start), elbow = at(arm.mid), wrist = at(arm.end);
    held[side] = volumes;
    for (std::size_t c = 0; c < 2; ++c) held[side][c].radius = std::min(volumes[c].radius, inputDepth[side][c]);
    const Vec3 outward = heading.right * (side == 0 ? -1.0 : 1.0);
    // Out of reach, the arm would stop short on the line to the target, possibly inside the body: bring
    // the target into reach first, then slide it out of the body at that reach. The solve then meets it
    // exactly (no second softening).
    Vec3 target = reachableTarget(shoulder, elbow, wrist, targets.wrist[side], settings_.arms);
    if (keepOutOfVolumesOnSphere(target, held[side], shoulder, outward) > 0.0 && limit) ++report.keptOut;
    TwoBoneIkSettings exact = settings_.arms;
    exact.softReach = 0.0;
    TwoBoneIkInput limbIn;
    limbIn.start = shoulder, limbIn.mid = elbow, limbIn.end = wrist;
    limbIn.target = target;
    limbIn.pole = targets.elbow[side];
    limbIn.bendHint = outward * 0.5 - heading.forward;  // elbows point back and a little out
    limbIn.hingeAxis = hingeOf(side, arm);
    limbIn.weight = std::clamp(targets.weight, 0.0, 1.0);
    const TwoBoneIkResult r = solveTwoBoneIk(limbIn, exact);
    applyLimb(arm, r);
    flexionCheck(shoulder, r.mid, r.end, settings_.arms.maxFlexion, shoulder, elbow, wrist);
    return limit && limitLimb(arm);
  };
  // Where the limit holds a hand inside the body, the hand wins, but only as far as it must: the arm's
  // two joints move from the limited pose toward the unlimited solve until the wrist is just outside.
  std::array<bool, 2> armCut{};
  for (int side = 0; side < 2; ++side) armCut[side] = solveArm(side, true);
  if (armCut[0] || armCut[1]) {
    fk();
    for (int side = 0; side < 2; ++side) {
      if (!armCut[side]) continue;
      const Limb& arm = arms_[side];
      auto insideBody = [&](const Vec3& wrist) {
        for (const KeepOutVolume& v : held[side])
          if (distanceToCore(wrist, v) < v.radius - 1e-3) return true;
        return false;
      };
      if (!insideBody(at(arm.end))) continue;
      const Quat startLimited = rotations[arm.start], midLimited = rotations[arm.mid];
      rotations[arm.start] = ctx.input[static_cast<std::size_t>(arm.start)];
      rotations[arm.mid] = ctx.input[static_cast<std::size_t>(arm.mid)];
      fk();
      solveArm(side, false);
      const Quat startFree = rotations[arm.start], midFree = rotations[arm.mid];
      // The wrist for a blend t of the two poses: forward kinematics along the arm only.
      auto wristAt = [&](double t) {
        rotations[arm.start] = glm::normalize(glm::slerp(startLimited, startFree, t));
        rotations[arm.mid] = glm::normalize(glm::slerp(midLimited, midFree, t));
        const auto parent = static_cast<std::size_t>(parents_[static_cast<std::size_t>(arm.start)]);
        Vec3 pos = ctx.worldPos[parent];
        Quat rot = ctx.worldRot[parent];
        for (int j : arm.path) {
          pos += rot * translations[j];
          rot = rot * rotations[j];
        }
        return frame_.toCanonical(pos);
      };
      double lo = 0.0, hi = 1.0;
      for (int i = 0; i < 12; ++i) {
        const double mid = 0.5 * (lo + hi);
        (insideBody(wristAt(mid)) ? lo : hi) = mid;
      }
      wristAt(hi);
      ++report.keptOverContinuity;
    }
  }

  std::copy(ctx.input.begin(), ctx.input.end(), ctx.previousInput.begin());
  std::copy(rotations.begin(), rotations.begin() + static_cast<std::ptrdiff_t>(n), ctx.previousOutput.begin());
  ctx.hasHistory = true;
  return report;
}

}  // namespace eemc
