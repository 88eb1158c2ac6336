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
inline constexpr double kSweepSeconds = 0.5;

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
  if (auto st = validateSkeleton(skeleton); !st) return st.error();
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
  solver.neckRest_ = glm::normalize(restRotationOf(skeleton, solver.neck_));
  auto spine = JacobianIkSolver<S>::create(skeleton, solver.pelvis_, solver.neck_, settings.spine);
  if (!spine) return Error{spine.error().code, "IK spine (pelvis to neck): " + spine.error().message};
  solver.spine_ = std::move(spine).value();
  solver.cosArmFold_ = std::cos(settings.arms.maxFlexion);
  solver.cosLegFold_ = std::cos(settings.legs.maxFlexion);

  auto isAncestor = [&](int a, int j) {
    for (int p = T::parent(skeleton, j); p >= 0; p = T::parent(skeleton, p))
      if (p == a) return true;
    return false;
  };
  const Role limbRoles[4][3] = {{Role::kLeftShoulder, Role::kLeftElbow, Role::kLeftWrist},
                                {Role::kRightShoulder, Role::kRightElbow, Role::kRightWrist},
                                {Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle},
                                {Role::kRightHip, Role::kRightKnee, Role::kRightAnkle}};
  for (std::size_t l = 0; l < 4; ++l) {
    Limb limb;
    limb.start = role(limbRoles[l][0]), limb.mid = role(limbRoles[l][1]), limb.end = role(limbRoles[l][2]);
    if (!isAncestor(limb.start, limb.mid) || !isAncestor(limb.mid, limb.end))
      return makeError(ErrorCode::kValidationError, std::string("IK: ") + std::string(roleName(limbRoles[l][0])) + ", " +
                                                        std::string(roleName(limbRoles[l][1])) + " and " + std::string(roleName(limbRoles[l][2])) +
                                                        " are not one chain");
    for (int spineJoint : solver.spine_.chain())
      if (spineJoint == limb.start || spineJoint == limb.mid || isAncestor(limb.start, spineJoint))
        return makeError(ErrorCode::kValidationError,
                         std::string("IK: the ") + std::string(roleName(limbRoles[l][0])) + " chain and the spine (pelvis to neck) share joints");
    for (int j = limb.end; j != limb.start; j = T::parent(skeleton, j)) limb.path.push_back(j);
    limb.path.push_back(limb.start);
    std::reverse(limb.path.begin(), limb.path.end());
    if (l >= 2)
      for (int j = 0; j < solver.jointCount_; ++j)
        if (T::parent(skeleton, j) == limb.end) {
          limb.toe = j;
          break;
        }
    (l < 2 ? solver.arms_[l] : solver.legs_[l - 2]) = limb;
  }
  return solver;
}

template <HumanoidSkeleton S>
BodyIkReport BodyIkSolver<S>::solve(std::span<Vec3> translations, std::span<Quat> rotations, const BodyIkTargets& targets,
                                    const HeadingFrame& heading, double dt, BodyIkContext& ctx) const {
  BodyIkReport report;
  const auto n = static_cast<std::size_t>(jointCount_);
  if (!ctx.fits(n, spine_.chain().size())) ctx.prepare(*this);
  if (!(dt > 0.0)) ctx.reset();
  std::copy(rotations.begin(), rotations.begin() + static_cast<std::ptrdiff_t>(n), ctx.input.begin());
  Pass p{translations, rotations, targets, heading, dt, ctx, report};
  p.cosHalfMargin = std::cos(0.5 * settings_.maxExtraTurnSpeed * dt);

  readInput(p);
  solveTrunk(p);
  solveArms(p, solveLegs(p));

  std::copy(ctx.input.begin(), ctx.input.end(), ctx.previousInput.begin());
  std::copy(rotations.begin(), rotations.begin() + static_cast<std::ptrdiff_t>(n), ctx.previousOutput.begin());
  ctx.hasHistory = true;
  return report;
}

// The input as it is: feet orientations, leg extensions, how close each wrist already is to the body.
template <HumanoidSkeleton S>
void BodyIkSolver<S>::readInput(Pass& p) const {
  if (!p.ctx.inputKinematicsReady) forward(p);
  p.ctx.inputKinematicsReady = false;
  for (std::size_t side = 0; side < 2; ++side) {
    p.footWorld[side] = p.ctx.worldRot[static_cast<std::size_t>(legs_[side].end)];
    p.legExtension[side] = glm::length(at(p, legs_[side].end) - at(p, legs_[side].start));
  }
  // How close the capture's wrists came to the capture's body: the hands may come that close, no closer.
  const auto inputVolumes = capturedVolumes(p, captured(p, legs_[0].mid), captured(p, legs_[1].mid));
  sweepThighs(p);
  for (std::size_t side = 0; side < 2; ++side) {
    for (std::size_t v = 0; v < 2; ++v)
      p.wristDepth[side][v] = distanceToCoreCapped(captured(p, arms_[side].end), inputVolumes[v], inputVolumes[v].radius);
  }
}

// A joint of the capture (canonical): the targets' captured pose where there is one (a layered input),
// else the input itself.
template <HumanoidSkeleton S>
Vec3 BodyIkSolver<S>::captured(const Pass& p, int joint) const {
  return p.targets.captured.empty() ? at(p, joint) : frame_.toCanonical(p.targets.captured[static_cast<std::size_t>(joint)]);
}

template <HumanoidSkeleton S>
std::array<KeepOutVolume, 2> BodyIkSolver<S>::capturedVolumes(const Pass& p, const Vec3& leftKnee, const Vec3& rightKnee) const {
  return bodyKeepOutVolumes(captured(p, pelvis_), captured(p, neck_), captured(p, legs_[0].start), captured(p, legs_[1].start), leftKnee, rightKnee,
                            bodyScale_, settings_.torsoKeepOut, settings_.thighKeepOut);
}

// The thighs' sweep: running means (half a second) of each knee and of its distance from that mean;
// the swept hull and each wrist's depth in it.
template <HumanoidSkeleton S>
void BodyIkSolver<S>::sweepThighs(Pass& p) const {
  BodyIkContext& ctx = p.ctx;
  const double a = ctx.kneesSeen && p.dt > 0.0 ? 1.0 - std::exp(-p.dt / detail::kSweepSeconds) : 1.0;
  for (std::size_t side = 0; side < 2; ++side) {
    const Vec3 knee = p.heading.toLocal(captured(p, legs_[side].mid));
    if (!ctx.kneesSeen) ctx.kneeMean[side] = knee, ctx.kneeSwing[side] = 0.0;
    ctx.kneeMean[side] += a * (knee - ctx.kneeMean[side]);
    ctx.kneeSwing[side] += a * (glm::length(knee - ctx.kneeMean[side]) - ctx.kneeSwing[side]);
  }
  ctx.kneesSeen = true;
  // The swept hull grows by the knees' mean swing (a sine's mean distance is 2/pi of its amplitude),
  // as far down the thighs as their keep-out goes.
  const double swing = 0.5 * kPi * std::max(ctx.kneeSwing[0], ctx.kneeSwing[1]) * kThighKeepOutLength;
  p.sweep = capturedVolumes(p, p.heading.toWorld(ctx.kneeMean[0]), p.heading.toWorld(ctx.kneeMean[1]))[1];
  if (p.sweep.radius > 0.0) p.sweep.radius += swing;
  for (std::size_t side = 0; side < 2; ++side) p.wristDepth[side][2] = distanceToCoreCapped(captured(p, arms_[side].end), p.sweep, p.sweep.radius);
}

// Steps 1 to 3 and the continuity limit on the spine and neck.
template <HumanoidSkeleton S>
void BodyIkSolver<S>::solveTrunk(Pass& p) const {
  placePelvis(p);
  solveSpine(p);
  forward(p);
  setNeckPitch(p);
  bool spineCut = limitTurn(p, neck_);
  for (int j : spine_.chain()) spineCut |= limitTurn(p, j);
  if (spineCut) forward(p);
}

// Step 4 on both legs, with the continuity limit; returns where the knees went.
template <HumanoidSkeleton S>
std::array<Vec3, 2> BodyIkSolver<S>::solveLegs(Pass& p) const {
  std::array<Vec3, 2> knees{};
  bool legsCut = false;
  for (std::size_t side = 0; side < 2; ++side) {
    knees[side] = solveLeg(p, static_cast<int>(side));
    legsCut |= limitLimb(p, legs_[side]);
  }
  if (legsCut) {  // the continuity limit moved a knee from where the solve put it
    forward(p);
    for (std::size_t side = 0; side < 2; ++side) knees[side] = at(p, legs_[side].mid);
  }
  return knees;
}

// Steps 5 and 6 on both arms: hands held out of the body where the legs now are, never deeper than
// the input wrist was.
template <HumanoidSkeleton S>
void BodyIkSolver<S>::solveArms(Pass& p, const std::array<Vec3, 2>& knees) const {
  const auto volumes = bodyVolumes(p, knees[0], knees[1]);
  std::array<std::array<KeepOutVolume, 2>, 2> held{volumes, volumes};
  std::array<bool, 2> armCut{};
  for (std::size_t side = 0; side < 2; ++side) {
    for (std::size_t v = 0; v < 2; ++v) held[side][v].radius = std::min(volumes[v].radius, p.wristDepth[side][v]);
    armCut[side] = solveArm(p, static_cast<int>(side), held[side], true);
  }
  // On a changed input (the expression layer's) the last resort is skipped: pulling a hand out at once
  // against the limit is a visible pop, and the layer's hands drift in and out slowly, so one held a
  // few millimetres deep for a few frames is the lesser artifact.
  if ((armCut[0] || armCut[1]) && p.targets.captured.empty()) {
    forward(p);
    for (std::size_t side = 0; side < 2; ++side)
      if (armCut[side]) holdHandOut(p, static_cast<int>(side), held[side]);
  }
}

template <HumanoidSkeleton S>
void BodyIkSolver<S>::forward(Pass& p) const {
  auto& pos = p.ctx.worldPos;
  auto& rot = p.ctx.worldRot;
  for (std::size_t j = 0; j < static_cast<std::size_t>(jointCount_); ++j) {
    const int parent = parents_[j];
    if (parent < 0) {
      pos[j] = p.translations[j];
      rot[j] = p.rotations[j];
    } else {
      const auto q = static_cast<std::size_t>(parent);
      pos[j] = pos[q] + rot[q] * p.translations[j];
      rot[j] = rot[q] * p.rotations[j];
    }
  }
}

template <HumanoidSkeleton S>
Quat BodyIkSolver<S>::toNative(const Quat& canonicalDelta) const {
  if (frame_.up == Axis::kY) return canonicalDelta;  // canonical and native directions agree
  return glm::conjugate(toCanonical_) * canonicalDelta * toCanonical_;
}

template <HumanoidSkeleton S>
std::array<KeepOutVolume, 2> BodyIkSolver<S>::bodyVolumes(const Pass& p, const Vec3& leftKnee, const Vec3& rightKnee) const {
  return bodyKeepOutVolumes(at(p, pelvis_), at(p, neck_), at(p, legs_[0].start), at(p, legs_[1].start), leftKnee, rightKnee, bodyScale_,
                            settings_.torsoKeepOut, settings_.thighKeepOut);
}

// A target met (error: how far off) or out of reach (shortfall: by how much).
template <HumanoidSkeleton S>
void BodyIkSolver<S>::count(Pass& p, double shortfall, double error) const {
  if (shortfall > 1e-6) {
    ++p.report.unreachable;
    p.report.maxShortfall = std::max(p.report.maxShortfall, shortfall);
  } else {
    p.report.maxError = std::max(p.report.maxError, error);
  }
}

// 1. Pelvis: never so high that a leg cannot reach its ankle target (not beyond the soft reach, or the
// input's own extension where that is longer), lowered where a target is farther (a longer stride).
template <HumanoidSkeleton S>
void BodyIkSolver<S>::placePelvis(Pass& p) const {
  Vec3 shift = p.targets.pelvis - at(p, pelvis_);
  double highest = shift.y;
  for (std::size_t side = 0; side < 2; ++side) {
    const Limb& leg = legs_[side];
    const Vec3 hip = at(p, leg.start);
    const double full = glm::length(at(p, leg.mid) - hip) + glm::length(at(p, leg.end) - at(p, leg.mid));
    const double allowed = std::max(p.legExtension[side], (1.0 - settings_.legs.softReach) * full);
    // The hip at height offset y is in reach when (w.y + y)^2 + |w_horizontal|^2 <= allowed^2.
    const Vec3 w = hip + Vec3(shift.x, 0.0, shift.z) - p.targets.ankle[side];
    highest = std::min(highest, -w.y + std::sqrt(std::max(0.0, allowed * allowed - w.x * w.x - w.z * w.z)));
  }
  if (shift.y > 0.0 && highest < shift.y) count(p, shift.y - std::max(0.0, highest), 0.0);  // a raise the legs cannot follow
  // The drop below the rule's height comes at once (the feet must reach) but goes slowly: when the leg
  // that needed it lifts off, the pelvis rises over a tenth of a second instead of popping up.
  const double needed = std::max(0.0, shift.y - highest);
  const double easing = p.ctx.hasHistory ? 1.0 - std::exp(-p.dt / detail::kPelvisReleaseSeconds) : 1.0;
  p.ctx.pelvisDrop = std::max(needed, p.ctx.pelvisDrop - easing * (p.ctx.pelvisDrop - needed));
  shift.y -= p.ctx.pelvisDrop;
  p.carried = Vec3(0.0, -p.ctx.pelvisDrop, 0.0);

  const Vec3 native = frame_.directionFromCanonical(shift) / frame_.metresPerUnit;
  const auto pelvis = static_cast<std::size_t>(pelvis_);
  const int parent = parents_[pelvis];
  p.translations[pelvis] += parent >= 0 ? glm::conjugate(p.ctx.worldRot[static_cast<std::size_t>(parent)]) * native : native;
}

// 2. Spine to the neck target, from the pelvis' (shifted) world transform.
template <HumanoidSkeleton S>
void BodyIkSolver<S>::solveSpine(Pass& p) const {
  const auto pelvis = static_cast<std::size_t>(pelvis_);
  const int parent = parents_[pelvis];
  const Quat parentRot = parent >= 0 ? p.ctx.worldRot[static_cast<std::size_t>(parent)] : Quat(1, 0, 0, 0);
  const Vec3 parentPos = parent >= 0 ? p.ctx.worldPos[static_cast<std::size_t>(parent)] : Vec3(0.0);
  const Vec3 pelvisPos = parent >= 0 ? parentPos + parentRot * p.translations[pelvis] : p.translations[pelvis];
  const Quat pelvisRot = parentRot * p.rotations[pelvis];
  const JacobianIkReport spine =
      spine_.solve(p.translations, p.rotations, pelvisPos, pelvisRot, p.targets.neck + p.carried, p.ctx.spineChange, p.ctx.spineIterationLimit);
  p.report.spineIterations = spine.iterations;
  p.report.spineConverged = spine.converged;
  count(p, spine.pulledIn, spine.error);
}

// 3. Neck pitch, about the heading frame's lateral axis in the neck's parent frame (after the spine).
template <HumanoidSkeleton S>
void BodyIkSolver<S>::setNeckPitch(Pass& p) const {
  if (!(p.targets.neckPitchWeight > 0.0)) return;
  // The pitch is the neck's turn from its rest rotation (in the parent's frame: local = turn * rest).
  const Vec3 axis = glm::normalize(glm::conjugate(parentWorld(p, neck_)) * frame_.directionFromCanonical(p.heading.right));
  const auto neck = static_cast<std::size_t>(neck_);
  const Quat fromRest = p.rotations[neck] * glm::conjugate(neckRest_);
  p.rotations[neck] = glm::normalize(detail::withTwistAngle(fromRest, axis, p.targets.neckPitch, p.targets.neckPitchWeight) * neckRest_);
}

// The middle joint's hinge axis (canonical, world) from the input limb: its own bend where it is bent,
// the last bent frame's axis (carried in the upper segment's frame) where it is straight. A newly learnt
// axis takes over over a third of a second, so the bend plane and the twist ease in instead of jumping
// on the first bent frame (on a first frame there is nothing to be continuous with: trusted at once).
template <HumanoidSkeleton S>
Vec3 BodyIkSolver<S>::hingeAxis(Pass& p, int limbIndex, const Limb& limb) const {
  BodyIkContext& ctx = p.ctx;
  const Vec3 s0 = at(p, limb.start), m0 = at(p, limb.mid), e0 = at(p, limb.end);
  const Quat& upper = ctx.worldRot[static_cast<std::size_t>(limb.start)];
  const auto i = static_cast<std::size_t>(limbIndex);
  Vec3 now = glm::cross(m0 - s0, e0 - m0);
  const double len = glm::length(now);
  const double bent = smoothStep(degToRad(5.0), degToRad(15.0), detail::limbFlexion(s0, m0, e0));
  if (len > 1e-12) {
    now /= len;
    if (bent >= 1.0) {
      ctx.hingeLocal[i] = glm::conjugate(upper) * frame_.directionFromCanonical(now);
      ctx.hingeKnown[i] = true;
    }
  }
  if (ctx.hingeKnown[i]) ctx.hingeTrust[i] = ctx.hasHistory ? std::min(1.0, ctx.hingeTrust[i] + p.dt / detail::kHingeTrustSeconds) : 1.0;
  const Vec3 remembered = ctx.hingeKnown[i] ? frame_.directionToCanonical(upper * ctx.hingeLocal[i]) : Vec3(0.0);
  return ctx.hingeTrust[i] * (len > 1e-12 ? bent * now + (1.0 - bent) * remembered : remembered);
}

// Applies a two-bone result (world deltas, canonical frame) to the limb's start and middle joints and
// returns the world rotation the end joint's parent has afterwards (joints between the three keep their
// local rotations, so they turn with the joint above them).
template <HumanoidSkeleton S>
Quat BodyIkSolver<S>::applyLimb(Pass& p, const Limb& limb, const TwoBoneIkResult& r) const {
  const Quat startDelta = toNative(r.startDelta), midDelta = toNative(r.midDelta);
  const auto start = static_cast<std::size_t>(limb.start), mid = static_cast<std::size_t>(limb.mid);
  p.rotations[start] = applyWorldRotationDelta(p.rotations[start], parentWorld(p, limb.start), startDelta);
  p.rotations[mid] = applyWorldRotationDelta(p.rotations[mid], startDelta * parentWorld(p, limb.mid), midDelta);
  count(p, r.shortfall > 1e-6 ? r.shortfall : 0.0, r.shortfall);
  return midDelta * startDelta * parentWorld(p, limb.end);
}

// A limb folded past its limit (or past the input's own fold a0-b0-c0, where that is more), compared as
// cosines of the flexion: no acos.
template <HumanoidSkeleton S>
void BodyIkSolver<S>::checkFlexion(Pass& p, const TwoBoneIkResult& r, double cosMaxFlexion, const Vec3& a, const Vec3& b, const Vec3& c) const {
  auto cosFlexion = [](const Vec3& x, const Vec3& y, const Vec3& z) {
    const Vec3 u = y - x, v = z - y;
    const double nu = glm::length(u), nv = glm::length(v);
    return nu > 1e-12 && nv > 1e-12 ? glm::dot(u, v) / (nu * nv) : 1.0;
  };
  if (cosFlexion(a, r.mid, r.end) < std::min(cosMaxFlexion, cosFlexion(a, b, c)) - 1e-9) ++p.report.hingeViolations;
}

// 7. Continuity: a joint's turn since the last frame limited to the input's own turn plus a margin (a
// safety net: the solves are continuous in their targets). Returns whether it cut the turn.
template <HumanoidSkeleton S>
bool BodyIkSolver<S>::limitTurn(Pass& p, int joint) const {
  BodyIkContext& ctx = p.ctx;
  if (!ctx.hasHistory || !(settings_.maxExtraTurnSpeed > 0.0)) return false;
  const double margin = settings_.maxExtraTurnSpeed * p.dt;
  const auto j = static_cast<std::size_t>(joint);
  // Most joints turn by less than the margin alone: |dot| >= cos(margin / 2) says so without an acos.
  const Quat& last = ctx.previousOutput[j];
  const Quat& now = p.rotations[j];
  if (std::abs(last.w * now.w + last.x * now.x + last.y * now.y + last.z * now.z) >= p.cosHalfMargin) return false;
  const double inputTurn = detail::rotationAngle(ctx.previousInput[j], ctx.input[j]);
  if (detail::rotationAngle(last, now) <= inputTurn + margin) return false;
  // Where the last output goes if it turns as the input did; from there, at most `margin` toward the solve.
  const Quat follow = glm::normalize(last * (glm::conjugate(ctx.previousInput[j]) * ctx.input[j]));
  const double gap = detail::rotationAngle(follow, now);
  if (gap <= margin) return false;
  p.rotations[j] = glm::normalize(glm::slerp(follow, now, margin / gap));
  ++p.report.rateLimited;
  return true;
}

template <HumanoidSkeleton S>
bool BodyIkSolver<S>::limitLimb(Pass& p, const Limb& limb) const {
  bool cut = false;
  for (int j : {limb.start, limb.mid, limb.end}) cut |= limitTurn(p, j);
  return cut;
}

// 4. A leg: the knee toward the input's own knee, hinted by the toes; the foot keeps its input world
// orientation. Returns where the knee went.
template <HumanoidSkeleton S>
Vec3 BodyIkSolver<S>::solveLeg(Pass& p, int side) const {
  const auto i = static_cast<std::size_t>(side);
  const Limb& leg = legs_[i];
  const Vec3 hip = at(p, leg.start), knee = at(p, leg.mid), ankle = at(p, leg.end);
  Vec3 hint = p.heading.forward;
  if (leg.toe >= 0) {
    Vec3 toes = at(p, leg.toe) - ankle;
    toes.y = 0.0;
    if (glm::length(toes) > 1e-3 * bodyScale_) hint = toes;
  }
  TwoBoneIkInput in;
  in.start = hip, in.mid = knee, in.end = ankle;
  in.target = p.targets.ankle[i];
  in.pole = knee;
  in.bendHint = hint;
  in.hingeAxis = hingeAxis(p, 2 + side, leg);
  in.exactReach = p.legExtension[i];
  const TwoBoneIkResult r = solveTwoBoneIk(in, settings_.legs);
  const Quat ankleParent = applyLimb(p, leg, r);
  p.rotations[static_cast<std::size_t>(leg.end)] = glm::normalize(glm::conjugate(ankleParent) * p.footWorld[i]);
  checkFlexion(p, r, cosLegFold_, hip, knee, ankle);
  return r.mid;
}

// 5 and 6. An arm: the wrist target brought into reach (out of reach, the arm would stop short on the
// line to the target, possibly inside the body), slid out of the held volumes at that reach, then solved
// exactly (no second softening), the elbow toward its target. Returns whether the continuity limit cut a
// turn (when `limit`).
template <HumanoidSkeleton S>
bool BodyIkSolver<S>::solveArm(Pass& p, int side, const std::array<KeepOutVolume, 2>& held, bool limit) const {
  const auto i = static_cast<std::size_t>(side);
  const Limb& arm = arms_[i];
  const Vec3 shoulder = at(p, arm.start), elbow = at(p, arm.mid), wrist = at(p, arm.end);
  const Vec3 outward = p.heading.right * (side == 0 ? -1.0 : 1.0);
  Vec3 target = p.targets.wrist[i] + p.carried;
  {
    // First out of the region the thighs sweep (it moves slowly), so a hand is not pushed about by each
    // passing thigh, never deeper than the input wrist was; then out of the body as it is this frame.
    std::array<KeepOutVolume, 1> sweep{p.sweep};
    sweep[0].radius = std::min(p.sweep.radius, p.wristDepth[i][2]);
    keepOutOfVolumes(target, sweep, outward);
  }
  target = reachableTarget(shoulder, elbow, wrist, target, settings_.arms);
  if (keepOutOfVolumesOnSphere(target, held, shoulder, outward) > 0.0 && limit) ++p.report.keptOut;
  TwoBoneIkSettings exact = settings_.arms;
  exact.softReach = 0.0;
  TwoBoneIkInput in;
  in.start = shoulder, in.mid = elbow, in.end = wrist;
  in.target = target;
  in.pole = p.targets.elbow[i] + p.carried;
  in.bendHint = outward * 0.5 - p.heading.forward;  // elbows point back and a little out
  in.hingeAxis = hingeAxis(p, side, arm);
  in.weight = std::clamp(p.targets.weight, 0.0, 1.0);
  const TwoBoneIkResult r = solveTwoBoneIk(in, exact);
  applyLimb(p, arm, r);
  checkFlexion(p, r, cosArmFold_, shoulder, elbow, wrist);
  return limit && limitLimb(p, arm);
}

// Where the continuity limit holds a hand inside the body, the hand wins, but only as far as it must:
// from where the limit left it, the wrist is moved out by the shortest way (the nearest surface point,
// however it got in) and the arm solved to there from its limited pose.
template <HumanoidSkeleton S>
void BodyIkSolver<S>::holdHandOut(Pass& p, int side, const std::array<KeepOutVolume, 2>& held) const {
  const Limb& arm = arms_[static_cast<std::size_t>(side)];
  Vec3 wrist = at(p, arm.end);
  bool inside = false;
  for (int round = 0; round < 4; ++round)
    for (const KeepOutVolume& v : held) {
      const CoreContact c = coreContact(wrist, v);
      if (!(v.radius > 0.0) || c.distance >= v.radius - 1e-3) continue;
      const Vec3 n = glm::length(c.normal) > 0.0 ? c.normal : p.heading.right * (side == 0 ? -1.0 : 1.0);
      wrist = c.closest + v.radius * n;
      inside = true;
    }
  if (!inside) return;
  TwoBoneIkSettings exact = settings_.arms;
  exact.softReach = 0.0;
  TwoBoneIkInput in;
  in.start = at(p, arm.start), in.mid = at(p, arm.mid), in.end = at(p, arm.end);
  in.target = wrist;
  in.pole = in.mid;  // keep the limited elbow's plane: the smallest change
  in.hingeAxis = hingeAxis(p, side, arm);
  const BodyIkReport before = p.report;
  applyLimb(p, arm, solveTwoBoneIk(in, exact));
  p.report.unreachable = before.unreachable;  // the arm's target was counted once already
  p.report.maxShortfall = before.maxShortfall;
  p.report.maxError = before.maxError;
  ++p.report.keptOverContinuity;
}

}  // namespace eemc
