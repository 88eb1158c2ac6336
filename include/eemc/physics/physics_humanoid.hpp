#pragma once
// PhysicsHumanoid: a Bullet (btMultiBody, Featherstone) humanoid built from any role-mapped rig
// (docs/physics.md; docs/method.md, Physics). Fifteen links, one per role: the pelvis is the floating
// base; chest, neck, hips, ankles and shoulders are spherical joints, knees and elbows hinges with
// limits, wrists fixed (as in the original DeepMimic humanoid, which has no wrist gains). Capsules per
// bone, a box per foot, a ground plane with friction 0.9. Every actuated joint is driven by an implicit
// (stable) PD servo (stable_pd.hpp) toward the target's pose and velocity, with the original's gains and
// torque limits scaled to the character. Balance feedback retargets the hips (a stance hip holds the
// pelvis, a swing thigh places the foot); feed-forward torques carry the limbs against gravity and put
// the body's weight through the planted legs; a light residual PD force and torque on the pelvis
// (reported, capped by a setting) helps, its horizontal target following the planted feet.
//
// Geometry comes from the skeleton and a reference motion: link frames are the role joints' frames
// with the rest pose's turn taken out (so a rig's bind frames change nothing, and joint angles count
// from the rest pose: knees and elbows straight), bone vectors and pivots are averaged over the
// reference poses (joints between two roles, such as a spine or a clavicle, are folded into the parent
// link), the hinge axis of a knee or elbow is the principal axis of its rotations in the reference,
// and each foot's sole is fitted to the frame in which that ankle is lowest. Everything runs in EEMC's
// canonical frame (Y up, metres).
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include <eemc/bvh/skeleton.hpp>
#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/math.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/core/result.hpp>
#include <eemc/core/right_handed_view.hpp>
#include <eemc/core/skeleton_traits.hpp>
#include <eemc/physics/stable_pd.hpp>

#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>

namespace eemc::physics {

enum class JointKind { kRoot, kSpherical, kRevolute, kFixed };

// Links in this order everywhere (observation, action, reports).
inline constexpr std::size_t kLinkCount = 15;
inline constexpr std::array<Role, kLinkCount> kLinkRoles = {Role::kPelvis,        Role::kChest,        Role::kNeck,      Role::kLeftHip,
                                                            Role::kLeftKnee,      Role::kLeftAnkle,    Role::kRightHip,  Role::kRightKnee,
                                                            Role::kRightAnkle,    Role::kLeftShoulder, Role::kLeftElbow, Role::kLeftWrist,
                                                            Role::kRightShoulder, Role::kRightElbow,   Role::kRightWrist};
inline constexpr std::array<int, kLinkCount> kLinkParents = {-1, 0, 1, 0, 3, 4, 0, 6, 7, 1, 9, 10, 1, 12, 13};
inline constexpr std::array<JointKind, kLinkCount> kLinkKinds = {
    JointKind::kRoot,      JointKind::kSpherical, JointKind::kSpherical, JointKind::kSpherical, JointKind::kRevolute,
    JointKind::kSpherical, JointKind::kSpherical, JointKind::kRevolute,  JointKind::kSpherical, JointKind::kSpherical,
    JointKind::kRevolute,  JointKind::kFixed,     JointKind::kSpherical, JointKind::kRevolute,  JointKind::kFixed};
inline constexpr bool isFootLink(std::size_t l) { return l == 5 || l == 8; }
inline constexpr std::array<std::size_t, 2> kFootLinks = {5, 8};                                  // left, right
inline constexpr std::array<std::array<std::size_t, 3>, 2> kLegLinks = {{{3, 4, 5}, {6, 7, 8}}};  // hip, knee, ankle

// The original's humanoid (DeepMimic; docs/method.md, Physics): kg, and Kp (N m/rad), Kd (N m s/rad), torque limit (N m) per link.
struct LinkGains {
  double mass, kp, kd, maxTorque;
};
inline constexpr std::array<LinkGains, kLinkCount> kSpecGains = {{
    {6.0, 0, 0, 0},          // pelvis (floating base)
    {14.0, 1000, 100, 200},  // chest
    {2.0, 100, 10, 50},      // neck
    {4.5, 500, 50, 200},     // l hip
    {3.0, 500, 50, 150},     // l knee
    {1.0, 400, 40, 90},      // l ankle
    {4.5, 500, 50, 200},     // r hip
    {3.0, 500, 50, 150},     // r knee
    {1.0, 400, 40, 90},      // r ankle
    {1.5, 400, 40, 100},     // l shoulder
    {1.0, 300, 30, 60},      // l elbow
    {0.5, 0, 0, 0},          // l wrist (fixed)
    {1.5, 400, 40, 100},     // r shoulder
    {1.0, 300, 30, 60},      // r elbow
    {0.5, 0, 0, 0},          // r wrist (fixed)
}};
inline constexpr double kSpecTotalMass = 45.0;  // kg, sum of the table

struct PhysicsSettings {
  double controlHz = 30.0;
  int substeps = 20;  // 20 x 1/600 s per control step
  int solverIterations = 10;
  double groundFriction = 0.9;
  // Mass of the character; <= 0: 45 kg x (L / 0.8314)^3 (same density as the original's humanoid).
  double totalMass = 0.0;
  // Multiplies every Kp, Kd and torque limit after the automatic (M / 45) (L / 0.8314)^2 scaling.
  double gainScale = 1.0;
  // Residual root support: an implicit PD on the pelvis toward the target root (StablePdRootServo),
  // force = M (w^2 (p* - p) + 2 z w (v* - v)), torque = M L^2 (wa^2 log(q* q^-1) + 2 za wa (w* - w)),
  // both evaluated at the end of the substep.
  bool residualRoot = true;
  double rootLinearOmega = 4.0, rootLinearZeta = 1.0;     // rad/s
  double rootAngularOmega = 12.0, rootAngularZeta = 1.0;  // rad/s
  double rootMaxForceBodyWeights = 2.0;                   // force limit, in body weights (M g)
  double rootMaxTorqueBodyWeights = 2.0;                  // torque limit, in M g L
  double hingeMarginDeg = 10.0;                           // hinge limits: the reference range widened by this, and at least [0, 150] deg of flexion
  // The residual's horizontal target follows the planted feet: the reference root shifted by how far
  // the simulated planted ankles are from the target's, that shift low-passed at this rate (1/s).
  // A root towed along the reference path drags feet that cannot keep up; 0 tows it.
  double rootFollowsFeetRate = 20.0;
  // Weight support through the legs: every joint carries its limb against gravity, and a foot that
  // touches the ground while the target plants it pushes up with its share of the body's weight plus a
  // vertical PD on the pelvis, G = M (g + w^2 (y* - y) + 2 z w (v* - v)), as the leg's joint torques
  // (p_joint - contact) x G (the Jacobian transpose). The residual root servo makes up the rest.
  bool legSupport = true;
  double legSupportOmega = 10.0, legSupportZeta = 1.0;  // rad/s
  // The joint servos track the target's velocity too (the change from the previous control step's
  // target), not only its pose: a servo aiming at a pose with zero velocity lags a moving target.
  bool targetVelocity = true;
  // Balance feedback on the hips (after SIMBICON): a stance hip (its foot planted by the target and on
  // the ground) servos the pelvis toward the target's world orientation against the thigh, with this
  // weight in [0, 1] (0: the hip's own target) ...
  double stanceHipPelvisWeight = 1.0;
  // ... with its gains and torque limit multiplied by this (it carries the trunk, not only its limb) ...
  double stanceHipGainScale = 3.0;
  // ... a swing thigh keeps the target's world orientation with this weight in [0, 1] (0: it follows
  // the pelvis's tilt) ...
  double swingThighWorldWeight = 1.0;
  // ... and is turned (at most 0.6 rad) to step toward c_d (d - d*) + c_v (v - v*): d the pelvis's
  // horizontal offset from the stance ankle, v its velocity, starred the target's. rad/m, rad/(m/s).
  double footPlacementPosition = 0.3, footPlacementVelocity = 0.1;
};

// Per-link geometry and servo parameters (computed once by create()).
struct LinkModel {
  Role role = Role::kPelvis;
  int joint = -1;   // skeleton joint of the role
  int parent = -1;  // parent link
  JointKind kind = JointKind::kRoot;
  double mass = 0, kp = 0, kd = 0, maxTorque = 0;
  Vec3 inertia{0.0};             // diagonal, Bullet link frame
  Quat jointToBody{1, 0, 0, 0};  // C: Bullet link frame = joint frame * C
  Vec3 comInBody{0.0};           // joint origin -> COM, Bullet link frame
  Vec3 pivotInParentJoint{0.0};  // this joint's origin in the parent role joint's frame (metres)
  Vec3 hingeAxis{1, 0, 0};       // revolute: in the Bullet link frame
  double hingeLo = 0, hingeHi = 0;
  Quat fixedRel{1, 0, 0, 0};  // fixed: joint-frame rotation relative to the parent link's joint frame
  enum class Shape { kCapsule, kBox } shape = Shape::kCapsule;
  double radius = 0, halfLength = 0;  // capsule along the Bullet link's Y axis
  Vec3 halfExtents{0.0};              // box, centred on the COM
};

// Targets for one control step, in Bullet terms.
struct LinkTargets {
  std::array<btQuaternion, kLinkCount> jointQuat;  // spherical: joint quaternion; revolute: ignored
  std::array<double, kLinkCount> hingeAngle{};
  std::array<Quat, kLinkCount> relative;  // joint-frame rotation relative to the parent (all links >= 1)
  Vec3 rootCom{0.0};                      // base COM, world (canonical)
  Quat rootBody{1, 0, 0, 0};              // base (Bullet frame) orientation
  std::array<bool, 2> footPlanted{};      // left, right: the target's ankle within 0.04 L of its lowest
  std::array<Vec3, 2> ankle{};            // left, right: the target's ankle positions, world
};

struct SubstepReport {
  double residualForce = 0, residualTorque = 0;  // N, N m
  Vec3 force{0.0}, torque{0.0};                  // world
  bool nonFootContact = false;
};

namespace detail {
inline btVector3 toBt(const Vec3& v) { return btVector3(btScalar(v.x), btScalar(v.y), btScalar(v.z)); }
inline btQuaternion toBt(const Quat& q) { return btQuaternion(btScalar(q.x), btScalar(q.y), btScalar(q.z), btScalar(q.w)); }
inline Vec3 fromBt(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
inline Quat fromBt(const btQuaternion& q) { return glm::normalize(Quat(q.w(), q.x(), q.y(), q.z())); }
inline Vec3 logQuat(Quat q) {
  if (q.w < 0) q = -q;
  const Vec3 v(q.x, q.y, q.z);
  const double s = glm::length(v);
  if (s < 1e-12) return 2.0 * v;
  return v * (2.0 * std::atan2(s, q.w) / s);
}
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
inline double rotationAngle(const Quat& a, const Quat& b) {
  const double d = std::min(1.0, std::abs(glm::dot(a, b)));
  return 2.0 * std::acos(d);
}
}  // namespace detail

// Link states for observations: world COM positions, orientations (Bullet link frames), velocities.
struct LinkState {
  std::array<Vec3, kLinkCount> pos, vel, omega;
  std::array<Quat, kLinkCount> rot;
};

// The world transforms of the role joints (canonical frame) of one pose.
struct RoleFrames {
  std::array<Vec3, kLinkCount> pos{};
  std::array<Quat, kLinkCount> rot{};
};

// S: any rig with SkeletonTraits (skeleton_traits.hpp): bind rotations, up axis, units and handedness
// are the rig's own; poses in and out are the rig's.
template <HumanoidSkeleton S>
class PhysicsHumanoid {
 public:
  // What the humanoid measures the rig on: the rig, or its right-handed view (right_handed_view.hpp).
  using Rig = typename RightHandedRig<S>::View;

  // `reference`: poses of the motion to be tracked (geometry, hinge axes and the feet are fitted to it).
  // `skeleton` must outlive the humanoid.
  static Result<std::unique_ptr<PhysicsHumanoid>> create(const S& skeleton, std::span<const Pose> reference, const PhysicsSettings& settings = {}) {
    if (auto st = validateSkeleton(skeleton); !st) return makeError(st.error().code, "physics: " + st.error().message);
    if (reference.empty()) return makeError(ErrorCode::kInvalidArgument, "physics: the reference motion has no frames");
    if (!(settings.controlHz > 0) || settings.substeps < 1 || settings.solverIterations < 1 || !(settings.groundFriction >= 0) ||
        !(settings.gainScale > 0) || !std::isfinite(settings.totalMass) ||
        !(settings.rootFollowsFeetRate >= 0 && std::isfinite(settings.rootFollowsFeetRate)) ||
        !(settings.legSupportOmega >= 0 && std::isfinite(settings.legSupportOmega)) ||
        !(settings.legSupportZeta >= 0 && std::isfinite(settings.legSupportZeta)))
      return makeError(ErrorCode::kInvalidArgument,
                       "physics: settings out of range (controlHz > 0, substeps >= 1, friction >= 0, gainScale > 0, "
                       "rootFollowsFeetRate, legSupportOmega and legSupportZeta finite and >= 0)");
    if (!(settings.stanceHipPelvisWeight >= 0 && settings.stanceHipPelvisWeight <= 1) ||
        !(settings.swingThighWorldWeight >= 0 && settings.swingThighWorldWeight <= 1))
      return makeError(ErrorCode::kInvalidArgument, "physics: stanceHipPelvisWeight and swingThighWorldWeight must be in [0, 1]");
    if (!(settings.stanceHipGainScale > 0 && std::isfinite(settings.stanceHipGainScale)))
      return makeError(ErrorCode::kInvalidArgument, "physics: stanceHipGainScale must be finite and > 0");
    if (!(settings.footPlacementPosition >= 0 && std::isfinite(settings.footPlacementPosition)) ||
        !(settings.footPlacementVelocity >= 0 && std::isfinite(settings.footPlacementVelocity)))
      return makeError(ErrorCode::kInvalidArgument, "physics: footPlacementPosition and footPlacementVelocity must be finite and >= 0");
    for (std::size_t f = 0; f < reference.size(); ++f)
      if (auto st = validatePose(skeleton, reference[f].translations, reference[f].rotations); !st)
        return makeError(ErrorCode::kInvalidArgument, "physics: reference frame " + std::to_string(f) + ": " + st.error().message);
    std::unique_ptr<PhysicsHumanoid> h(new PhysicsHumanoid(skeleton, settings));
    if (auto st = h->buildModel(reference); !st) return st.error();
    h->buildWorld();
    return h;
  }
  static Result<std::unique_ptr<PhysicsHumanoid>> create(const S&& skeleton, std::span<const Pose> reference,
                                                         const PhysicsSettings& settings = {}) = delete;

  PhysicsHumanoid(const PhysicsHumanoid&) = delete;
  PhysicsHumanoid& operator=(const PhysicsHumanoid&) = delete;
  ~PhysicsHumanoid() {
    if (!world_) {  // buildModel() failed: nothing was added to a world
      for (auto* c : motors_) delete c;
      for (auto* c : colliders_) delete c;
      delete body_;
      return;
    }
    if (rootServo_) world_->removeMultiBodyConstraint(rootServo_.get());
    for (auto* c : motors_) {
      world_->removeMultiBodyConstraint(c);
      delete c;
    }
    for (auto* c : colliders_) {
      world_->removeCollisionObject(c);
      delete c;
    }
    if (body_) {
      world_->removeMultiBody(body_);
      delete body_;
    }
    world_->removeCollisionObject(ground_.get());
  }

  const S& skeleton() const { return *skeleton_; }
  const PhysicsSettings& settings() const { return settings_; }
  const LinkModel& link(std::size_t l) const { return links_[l]; }
  double totalMass() const { return totalMass_; }
  double bodyScale() const { return L_; }
  double groundHeight() const { return groundY_; }
  double controlDt() const { return 1.0 / settings_.controlHz; }
  double substepDt() const { return controlDt() / settings_.substeps; }
  // Mean pelvis height above the ground in the reference (the "standing height").
  double standingPelvisHeight() const { return standingHeight_; }
  btMultiBody* multiBody() { return body_; }
  btMultiBodyDynamicsWorld* world() { return world_.get(); }

  // --- conversions between poses and link terms -------------------------------------------

  void roleFrames(const Pose& pose, RoleFrames& out) const {
    forwardKinematics(rig(), inRig(pose), worldPos_, worldRot_);
    const Quat rc = frame_.rotationToCanonical();
    for (std::size_t l = 0; l < kLinkCount; ++l) {
      const int j = links_[l].joint;
      out.pos[l] = frame_.toCanonical(worldPos_[j]);
      out.rot[l] = glm::normalize(rc * worldRot_[j] * restTurn_[l]);
    }
  }

  void targetsFromPose(const Pose& pose, LinkTargets& t) const {
    roleFrames(pose, frames_);
    targetsFromFrames(frames_, t);
  }

  void targetsFromFrames(const RoleFrames& fr, LinkTargets& t) const {
    for (std::size_t l = 1; l < kLinkCount; ++l) {
      const LinkModel& m = links_[l];
      t.relative[l] = glm::normalize(glm::conjugate(fr.rot[m.parent]) * fr.rot[l]);
      const Quat q = glm::normalize(glm::conjugate(m.jointToBody) * t.relative[l] * m.jointToBody);
      t.jointQuat[l] = detail::toBt(q);
      t.hingeAngle[l] = m.kind == JointKind::kRevolute ? std::clamp(detail::twistAngle(q, m.hingeAxis), m.hingeLo, m.hingeHi) : 0.0;
    }
    t.rootBody = glm::normalize(fr.rot[0] * links_[0].jointToBody);
    t.rootCom = fr.pos[0] + t.rootBody * links_[0].comInBody;
    for (int side = 0; side < 2; ++side) {
      t.ankle[side] = fr.pos[kFootLinks[side]];
      t.footPlanted[side] = t.ankle[side].y < lowestAnkle_[side] + 0.04 * L_;
    }
  }

  // Joint-frame rotations of the simulated links (relative to their parent link) and the pelvis.
  void simulatedFrames(RoleFrames& fr) const {
    for (std::size_t l = 0; l < kLinkCount; ++l) {
      const btTransform& tr = colliders_[l]->getWorldTransform();
      fr.rot[l] = simulatedLinkFrame(l);
      fr.pos[l] = detail::fromBt(tr.getOrigin()) - detail::fromBt(tr.getRotation()) * links_[l].comInBody;
    }
  }
  // The simulated world rotation of link l's frame (the role joint's, rest turn taken out).
  Quat simulatedLinkFrame(std::size_t l) const {
    return glm::normalize(detail::fromBt(colliders_[l]->getWorldTransform().getRotation()) * glm::conjugate(links_[l].jointToBody));
  }

  // Writes a skeleton pose with the given role-joint frames: role joints get the rotations of
  // `frames` (fixed links keep `base`'s), every other joint keeps `base`'s local values, and the root
  // translation moves so that the pelvis lands on frames.pos[0]. `out` may alias `base`.
  void poseFromFrames(const Pose& base, const RoleFrames& fr, Pose& out) const {
    if (work_.mirrors()) {
      work_.convertPose(base, rigPose_);
      poseFromFramesInRig(rigPose_, fr, rigPose_);
      work_.convertPose(rigPose_, out);
    } else {
      poseFromFramesInRig(base, fr, out);
    }
  }
  // poseFromFrames() on a pose of the working rig.
  void poseFromFramesInRig(const Pose& base, const RoleFrames& fr, Pose& out) const {
    const int n = RT::jointCount(rig());
    if (&out != &base) {
      std::copy(base.translations.begin(), base.translations.end(), out.translations.begin());
      std::copy(base.rotations.begin(), base.rotations.end(), out.rotations.begin());
    }
    const Quat rcInv = glm::conjugate(frame_.rotationToCanonical());
    for (int j = 0; j < n; ++j) {
      const int p = RT::parent(rig(), j);
      const int l = linkOfJoint_[j];
      if (l >= 0 && links_[l].kind != JointKind::kFixed) {
        const Quat wantNative = glm::normalize(rcInv * fr.rot[l] * glm::conjugate(restTurn_[l]));
        out.rotations[j] = p < 0 ? wantNative : glm::normalize(glm::conjugate(worldRot_[p]) * wantNative);
      }
      worldRot_[j] = p < 0 ? out.rotations[j] : glm::normalize(worldRot_[p] * out.rotations[j]);
      worldPos_[j] = p < 0 ? out.translations[j] : worldPos_[p] + worldRot_[p] * out.translations[j];
    }
    const Vec3 want = frame_.fromCanonical(fr.pos[0]);
    out.translations[0] += want - worldPos_[links_[0].joint];
  }

  // The pose the simulation shows now, on top of `base` (normally the target pose of this step).
  void simulatedPose(const Pose& base, Pose& out) const {
    simulatedFrames(simFrames_);
    poseFromFrames(base, simFrames_, out);
  }

  // --- simulation -------------------------------------------------------------------------

  // Puts the body in `pose` with the velocities of moving to `next` in `dt` seconds.
  void resetToPose(const Pose& pose, const Pose& next, double dt) {
    LinkTargets a, b;
    targetsFromPose(pose, a);
    targetsFromPose(next, b);
    body_->setBasePos(detail::toBt(a.rootCom));
    body_->setWorldToBaseRot(detail::toBt(glm::conjugate(a.rootBody)));
    body_->setBaseVel(detail::toBt((b.rootCom - a.rootCom) / dt));
    body_->setBaseOmega(detail::toBt(detail::logQuat(b.rootBody * glm::conjugate(a.rootBody)) / dt));
    for (std::size_t l = 1; l < kLinkCount; ++l) {
      const int bl = static_cast<int>(l) - 1;
      const LinkModel& m = links_[l];
      if (m.kind == JointKind::kSpherical) {
        const btQuaternion& q = a.jointQuat[l];
        const btScalar qp[4] = {q.x(), q.y(), q.z(), q.w()};
        body_->setJointPosMultiDof(bl, qp);
        const Vec3 w = detail::logQuat(glm::conjugate(detail::fromBt(a.jointQuat[l])) * detail::fromBt(b.jointQuat[l])) / dt;
        const btScalar qd[3] = {btScalar(w.x), btScalar(w.y), btScalar(w.z)};
        body_->setJointVelMultiDof(bl, qd);
      } else if (m.kind == JointKind::kRevolute) {
        body_->setJointPos(bl, btScalar(a.hingeAngle[l]));
        body_->setJointVel(bl, btScalar((b.hingeAngle[l] - a.hingeAngle[l]) / dt));
      }
    }
    body_->clearForcesAndTorques();
    body_->forwardKinematics(scratchQ_, scratchV_);
    body_->updateCollisionObjectWorldTransforms(scratchQ_, scratchV_);
    prevTarget_ = b;
    havePrevTarget_ = false;
    feetShift_ = Vec3(0.0);
  }

  // Sets the PD targets (and the residual root target) for the next control step.
  void setTargets(const LinkTargets& t) {
    const double dtc = controlDt();
    const bool moving = settings_.targetVelocity && havePrevTarget_;
    for (std::size_t l = 1; l < kLinkCount; ++l) {
      StablePdJointMotor* m = motorOfLink_[l];
      if (!m) continue;
      if (links_[l].kind == JointKind::kSpherical) {
        m->setTarget(t.jointQuat[l]);
        const Vec3 w =
            moving ? detail::logQuat(glm::conjugate(detail::fromBt(prevTarget_.jointQuat[l])) * detail::fromBt(t.jointQuat[l])) / dtc : Vec3(0.0);
        m->setTargetVelocity(detail::toBt(w));
      } else {
        m->setTarget(btScalar(t.hingeAngle[l]));
        m->setTargetVelocity(btVector3(btScalar(moving ? (t.hingeAngle[l] - prevTarget_.hingeAngle[l]) / dtc : 0.0), 0, 0));
      }
    }
    if (havePrevTarget_) {
      rootVelTarget_ = (t.rootCom - prevTarget_.rootCom) / dtc;
      rootOmegaTarget_ = detail::logQuat(t.rootBody * glm::conjugate(prevTarget_.rootBody)) / dtc;
    } else {
      rootVelTarget_ = detail::fromBt(body_->getBaseVel());
      rootOmegaTarget_ = detail::fromBt(body_->getBaseOmega());
    }
    rootComTarget_ = t.rootCom;
    rootBodyTarget_ = t.rootBody;
    footPlanted_ = t.footPlanted;
    targetAnkle_ = t.ankle;
    prevTarget_ = t;
    havePrevTarget_ = true;
  }

  // One substep of substepDt(): residual root force, leg support, Bullet step, contact check.
  SubstepReport substep() {
    SubstepReport r;
    followFeet();
    if (rootServo_)
      rootServo_->setTarget(detail::toBt(rootComTarget_ + feetShift_), detail::toBt(rootVelTarget_), detail::toBt(rootBodyTarget_),
                            detail::toBt(rootOmegaTarget_));
    const FootContacts feet = footContacts();
    applyBalance(feet);
    if (settings_.legSupport) applyLegSupport(feet);
    world_->stepSimulation(btScalar(substepDt()), 0, btScalar(substepDt()));
    r.nonFootContact = nonFootGroundContact();
    if (rootServo_) {
      btVector3 f, t;
      rootServo_->lastForceTorque(f, t);
      r.residualForce = f.length();
      r.residualTorque = t.length();
      r.force = detail::fromBt(f);
      r.torque = detail::fromBt(t);
    }
    return r;
  }

  // The ground contacts of each foot (left, right): how many points touch, and their sum (world).
  struct FootContacts {
    std::array<int, 2> points{0, 0};
    std::array<btVector3, 2> sum{btVector3(0, 0, 0), btVector3(0, 0, 0)};
  };
  FootContacts footContacts() const {
    FootContacts feet;
    btDispatcher* d = world_->getDispatcher();
    for (int i = 0; i < d->getNumManifolds(); ++i) {
      const btPersistentManifold* m = d->getManifoldByIndexInternal(i);
      const btCollisionObject* other = groundPartner(m);
      const bool groundFirst = m->getBody0() == ground_.get();
      for (int side = 0; side < 2; ++side) {
        if (other != colliders_[kFootLinks[side]]) continue;
        for (int c = 0; c < m->getNumContacts(); ++c) {
          const btManifoldPoint& pt = m->getContactPoint(c);
          if (pt.getDistance() > btScalar(0.005)) continue;
          feet.sum[side] += groundFirst ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB();
          ++feet.points[side];
        }
      }
    }
    return feet;
  }

  // Balance feedback on the hips' servo targets for the next substep (PhysicsSettings, balance).
  // A stance hip turns the pelvis, against its planted thigh, toward the target's world orientation; a
  // swing thigh keeps the target's world orientation rather than the pelvis's tilt, turned to step
  // where the pelvis's offset from the stance ankle and its velocity, against the target's, say it must.
  void applyBalance(const FootContacts& feet) {
    const double hold = settings_.stanceHipPelvisWeight, world = settings_.swingThighWorldWeight;
    const double cd = settings_.footPlacementPosition, cv = settings_.footPlacementVelocity;
    if (hold <= 0 && world <= 0 && cd == 0 && cv == 0) return;
    const Quat pelvisNow = simulatedLinkFrame(0);
    const Quat pelvisWant = glm::normalize(rootBodyTarget_ * glm::conjugate(links_[0].jointToBody));
    std::array<bool, 2> stance{};
    for (int side = 0; side < 2; ++side) stance[side] = footPlanted_[side] && feet.points[side] > 0;
    const Vec3 p = detail::fromBt(body_->getBasePos()), v = detail::fromBt(body_->getBaseVel());
    for (int side = 0; side < 2; ++side) {
      const std::size_t hip = kLegLinks[side][0];
      StablePdJointMotor* motor = motorOfLink_[hip];
      const LinkModel& m = links_[hip];
      const double k = stance[side] && hold > 0 ? settings_.stanceHipGainScale : 1.0;
      motor->setGains(btScalar(m.kp * k), btScalar(m.kd * k), btScalar(m.maxTorque * k));
      const Quat target = prevTarget_.relative[hip];
      Quat rel = target;  // planted by the target but not down yet: the hip's own target
      if (stance[side]) {
        rel = glm::normalize(glm::slerp(target, glm::normalize(glm::conjugate(pelvisWant) * simulatedLinkFrame(hip)), hold));
      } else if (!footPlanted_[side]) {
        Quat thigh = glm::normalize(glm::slerp(pelvisNow * target, pelvisWant * target, world));
        const int other = 1 - side;
        if (cd != 0 || cv != 0) {
          const Vec3 offset = (p - detail::fromBt(pivotOf(kFootLinks[other]))) - (rootComTarget_ + feetShift_ - targetAnkle_[other]);
          Vec3 e = cd * offset + cv * (v - rootVelTarget_);
          e.y = 0.0;
          const double a = glm::length(e);
          if (a > 1e-9) thigh = glm::normalize(axisAngle(glm::normalize(glm::cross(e, Vec3(0, 1, 0))), std::min(a, kMaxFootPlacementTurn)) * thigh);
        }
        rel = glm::normalize(glm::conjugate(pelvisNow) * thigh);
      }
      motor->setTarget(detail::toBt(glm::normalize(glm::conjugate(m.jointToBody) * rel * m.jointToBody)));
    }
  }
  static constexpr double kMaxFootPlacementTurn = 0.6;  // rad

  // Where the planted feet put the root: the mean horizontal offset of the simulated planted ankles
  // from the target's, low-passed (PhysicsSettings::rootFollowsFeetRate).
  void followFeet() {
    if (!(settings_.rootFollowsFeetRate > 0)) return;
    Vec3 sum(0.0);
    int n = 0;
    for (int side = 0; side < 2; ++side) {
      if (!footPlanted_[side]) continue;
      sum += detail::fromBt(pivotOf(kFootLinks[side])) - targetAnkle_[side];
      ++n;
    }
    if (n == 0) return;
    Vec3 want = sum / double(n);
    want.y = 0.0;
    feetShift_ += (want - feetShift_) * std::min(1.0, settings_.rootFollowsFeetRate * substepDt());
  }

  // Feed-forward joint torques for the next substep (PhysicsSettings::legSupport).
  void applyLegSupport(const FootContacts& feet) {
    const btVector3 up(0, btScalar(kGravity), 0);
    std::array<btVector3, kLinkCount> pivot, moment;  // moment: mass times COM, summed over the link's subtree
    std::array<btScalar, kLinkCount> mass;
    for (std::size_t l = 0; l < kLinkCount; ++l) {
      pivot[l] = pivotOf(l);
      mass[l] = btScalar(links_[l].mass);
      moment[l] = colliders_[l]->getWorldTransform().getOrigin() * mass[l];
    }
    for (std::size_t l = kLinkCount - 1; l >= 1; --l) {  // parents come first in the link order
      mass[kLinkParents[l]] += mass[l];
      moment[kLinkParents[l]] += moment[l];
    }
    std::array<btVector3, kLinkCount> torque;  // world, each joint on its child
    for (std::size_t l = 1; l < kLinkCount; ++l) torque[l] = (moment[l] - pivot[l] * mass[l]).cross(up);
    // A foot touching the ground pushes only where the target plants it: a swing foot that scrapes the
    // floor would otherwise be pressed into it.
    std::array<btVector3, 2> contact{};
    std::array<int, 2> touching{0, 0};
    for (int side = 0; side < 2; ++side)
      if (footPlanted_[side]) {
        touching[side] = feet.points[side];
        contact[side] = feet.sum[side];
      }
    if (touching[0] + touching[1] > 0) {
      const btScalar M = btScalar(totalMass_), w = btScalar(settings_.legSupportOmega), z = btScalar(settings_.legSupportZeta);
      const btVector3 p = body_->getBasePos(), v = body_->getBaseVel();
      const btScalar lift = M * (up.y() + w * w * (btScalar(rootComTarget_.y) - p.y()) + 2 * z * w * (btScalar(rootVelTarget_.y) - v.y()));
      const btVector3 G(0, btMax(btScalar(0), lift), 0);
      // Two feet down: the one nearer under the pelvis carries more.
      std::array<btScalar, 2> share{0, 0};
      for (int side = 0; side < 2; ++side) {
        if (!touching[side]) continue;
        contact[side] /= btScalar(touching[side]);
        btVector3 dxz = contact[side] - p;
        dxz.setY(0);
        share[side] = btScalar(1) / (btScalar(0.05 * L_) + dxz.length());
      }
      const btScalar total = share[0] + share[1];
      for (int side = 0; side < 2; ++side)
        if (touching[side])
          for (std::size_t l : kLegLinks[side]) torque[l] += (pivot[l] - contact[side]).cross(G * (share[side] / total));
    }
    for (std::size_t l = 1; l < kLinkCount; ++l) {
      const LinkModel& m = links_[l];
      if (m.kind != JointKind::kSpherical && m.kind != JointKind::kRevolute) continue;
      const int bl = static_cast<int>(l) - 1;
      // A joint's dofs are its child's frame axes; each stays within the joint's torque limit.
      const btVector3 local = colliders_[l]->getWorldTransform().getBasis().transpose() * torque[l];
      const btScalar lim = btScalar(m.maxTorque);
      if (m.kind == JointKind::kSpherical)
        for (int k = 0; k < 3; ++k) body_->addJointTorqueMultiDof(bl, k, btMax(-lim, btMin(lim, local[k])));
      else
        body_->addJointTorque(bl, btMax(-lim, btMin(lim, local.dot(detail::toBt(m.hingeAxis)))));
    }
  }

  // The body a contact manifold pairs with the ground; nullptr when the ground is not in it.
  const btCollisionObject* groundPartner(const btPersistentManifold* m) const {
    if (m->getBody0() == ground_.get()) return m->getBody1();
    return m->getBody1() == ground_.get() ? m->getBody0() : nullptr;
  }

  // The world position of link l's joint (the base: its COM).
  btVector3 pivotOf(std::size_t l) const {
    const btTransform& tr = colliders_[l]->getWorldTransform();
    return l == 0 ? tr.getOrigin() : tr * (-body_->getLink(static_cast<int>(l) - 1).m_dVector);
  }

  bool nonFootGroundContact() const {
    btDispatcher* d = world_->getDispatcher();
    for (int i = 0; i < d->getNumManifolds(); ++i) {
      const btPersistentManifold* m = d->getManifoldByIndexInternal(i);
      const btCollisionObject* other = groundPartner(m);
      if (!other) continue;
      bool touching = false;
      for (int c = 0; c < m->getNumContacts(); ++c) touching |= m->getContactPoint(c).getDistance() < btScalar(0.002);
      if (!touching) continue;
      const auto* lc = btMultiBodyLinkCollider::upcast(other);
      const int l = lc ? lc->m_link + 1 : -1;
      if (l < 0 || !isFootLink(static_cast<std::size_t>(l))) return true;
    }
    return false;
  }

  double pelvisHeight() const { return detail::fromBt(colliders_[0]->getWorldTransform().getOrigin()).y - groundY_; }

  void linkStates(LinkState& s) const {
    body_->compTreeLinkVelocities(&treeOmega_[0], &treeVel_[0]);
    for (std::size_t l = 0; l < kLinkCount; ++l) {
      const btTransform& tr = colliders_[l]->getWorldTransform();
      s.pos[l] = detail::fromBt(tr.getOrigin());
      s.rot[l] = detail::fromBt(tr.getRotation());
      // compTreeLinkVelocities reports each link's velocities in its own frame.
      s.vel[l] = s.rot[l] * detail::fromBt(treeVel_[l]);
      s.omega[l] = s.rot[l] * detail::fromBt(treeOmega_[l]);
    }
  }

 private:
  using RT = SkeletonTraits<Rig>;

  PhysicsHumanoid(const S& skeleton, const PhysicsSettings& settings)
      : skeleton_(&skeleton), work_(skeleton), settings_(settings), frame_(canonicalFrameOf(skeleton)) {
    const int n = SkeletonTraits<S>::jointCount(skeleton);
    worldPos_.resize(n);
    worldRot_.resize(n);
    linkOfJoint_.assign(n, -1);
    if (work_.mirrors()) rigPose_ = Pose(n);
  }

  const Rig& rig() const { return work_.view(); }
  // A pose of the rig as the working rig has it (a left-handed rig's mirrored into scratch).
  const Pose& inRig(const Pose& pose) const {
    if (!work_.mirrors()) return pose;
    work_.convertPose(pose, rigPose_);
    return rigPose_;
  }
  // For errors: the joint's name when the rig has names, else its index.
  std::string jointLabel(int j) const {
    if constexpr (requires(const S& x) { std::string(x.jointName(j)); })
      return "joint '" + std::string(skeleton_->jointName(j)) + "'";
    else
      return "joint " + std::to_string(j);
  }

  Status buildModel(std::span<const Pose> reference) {
    for (std::size_t l = 0; l < kLinkCount; ++l) {
      links_[l].role = kLinkRoles[l];
      links_[l].joint = RT::roleJoint(rig(), kLinkRoles[l]);
      links_[l].parent = kLinkParents[l];
      links_[l].kind = kLinkKinds[l];
      if (links_[l].joint < 0 || links_[l].joint >= RT::jointCount(rig()))
        return makeError(ErrorCode::kValidationError, "physics: role " + std::string(roleName(kLinkRoles[l])) + " is not mapped to a joint");
      if (linkOfJoint_[links_[l].joint] >= 0)
        return makeError(ErrorCode::kValidationError, "physics: two roles map to " + jointLabel(links_[l].joint));
      linkOfJoint_[links_[l].joint] = static_cast<int>(l);
    }
    // Each role's joint must descend from its parent role's joint.
    for (std::size_t l = 1; l < kLinkCount; ++l) {
      int j = RT::parent(rig(), links_[l].joint);
      while (j >= 0 && j != links_[links_[l].parent].joint) j = RT::parent(rig(), j);
      if (j < 0)
        return makeError(ErrorCode::kValidationError, "physics: " + jointLabel(links_[l].joint) + " (" + std::string(roleName(links_[l].role)) +
                                                          ") does not descend from the " + std::string(roleName(links_[links_[l].parent].role)) +
                                                          " joint");
    }

    PerRole<Vec3> rest{};  // role positions of the rest pose, for the body scale below
    {
      const Pose rp = restPose(rig());
      forwardKinematics(rig(), rp, worldPos_, worldRot_);
      for (std::size_t l = 0; l < kLinkCount; ++l) restTurn_[l] = glm::conjugate(worldRot_[links_[l].joint]);
      canonicalRolePositions(rig(), worldPos_, rest);
    }

    // Reference statistics in link frames.
    const std::size_t F = reference.size();
    std::vector<RoleFrames> fr(F);
    for (std::size_t f = 0; f < F; ++f) roleFrames(reference[f], fr[f]);
    auto inFrame = [&](std::size_t f, std::size_t parentLink, const Vec3& world) {
      return glm::conjugate(fr[f].rot[parentLink]) * (world - fr[f].pos[parentLink]);
    };
    auto meanInFrame = [&](std::size_t parentLink, auto worldOf) {
      Vec3 s(0.0);
      for (std::size_t f = 0; f < F; ++f) s += inFrame(f, parentLink, worldOf(f));
      return s / double(F);
    };
    for (std::size_t l = 1; l < kLinkCount; ++l)
      links_[l].pivotInParentJoint = meanInFrame(links_[l].parent, [&](std::size_t f) { return fr[f].pos[l]; });

    L_ = bodyScaleFromRest(rest);
    if (!(L_ > 0.05 && L_ < 10.0)) return makeError(ErrorCode::kValidationError, "physics: implausible body scale L = " + std::to_string(L_) + " m");
    const double s = L_ / kReferenceBodyScale;
    totalMass_ = settings_.totalMass > 0 ? settings_.totalMass : kSpecTotalMass * s * s * s;
    const double massScale = totalMass_ / kSpecTotalMass;
    const double gainScale = massScale * s * s * settings_.gainScale;

    // Ground: the lowest ankle of the reference sits 0.08 L above the ground unless the ground at
    // height 0 is plausible (lowest ankle between 0 and 0.25 L above it).
    double lowestAnkle = 1e9;
    for (std::size_t f = 0; f < F; ++f) lowestAnkle = std::min({lowestAnkle, fr[f].pos[5].y, fr[f].pos[8].y});
    groundY_ = (lowestAnkle > 0.0 && lowestAnkle < 0.25 * L_) ? 0.0 : lowestAnkle - 0.08 * L_;
    double pelvisSum = 0;
    for (std::size_t f = 0; f < F; ++f) pelvisSum += fr[f].pos[0].y - groundY_;
    standingHeight_ = pelvisSum / double(F);

    auto capsule = [&](LinkModel& m, const Vec3& from, const Vec3& to, double radius) {
      Vec3 d = to - from;
      double len = glm::length(d);
      if (len < 1e-4) {
        d = Vec3(0, 1, 0);
        len = 1e-4;
      }
      m.jointToBody = detail::rotationBetween(Vec3(0, 1, 0), d / len);
      m.shape = LinkModel::Shape::kCapsule;
      m.radius = radius;
      m.halfLength = 0.5 * len;
      m.comInBody = glm::conjugate(m.jointToBody) * (0.5 * (from + to));
      const double r2 = radius * radius, h = len + radius;  // solid cylinder of the capsule's length, approx.
      m.inertia = Vec3(m.mass * (3 * r2 + h * h) / 12.0, m.mass * r2 / 2.0, m.mass * (3 * r2 + h * h) / 12.0);
    };
    for (std::size_t l = 0; l < kLinkCount; ++l) {
      LinkModel& m = links_[l];
      const LinkGains& g = kSpecGains[l];
      m.mass = g.mass * massScale;
      m.kp = g.kp * gainScale;
      m.kd = g.kd * gainScale;
      m.maxTorque = g.maxTorque * gainScale;
    }
    // Bones: from the joint to its child role (mean over the reference, in the joint's frame).
    auto childPivot = [&](std::size_t child) { return links_[child].pivotInParentJoint; };
    const double r = L_;
    {
      const Vec3 lh = childPivot(3), rh = childPivot(6);
      LinkModel& m = links_[0];
      const Vec3 mid = 0.5 * (lh + rh);
      capsule(m, lh + 0.5 * (Vec3(0.0) - mid), rh + 0.5 * (Vec3(0.0) - mid), 0.11 * r);
    }
    capsule(links_[1], Vec3(0.0), childPivot(2), 0.13 * r);
    {
      // Neck + head: toward the neck joint's first child (the head) if any, else along chest -> neck.
      Vec3 dir(0.0);
      for (int j = 0; j < RT::jointCount(rig()); ++j)
        if (RT::parent(rig(), j) == links_[2].joint && linkOfJoint_[j] < 0 && glm::length(Vec3(RT::restOffset(rig(), j))) > 1e-9) {
          dir = meanInFrame(2, [&](std::size_t f) {
            forwardKinematics(rig(), inRig(reference[f]), worldPos_, worldRot_);
            return frame_.toCanonical(worldPos_[j]);
          });
          break;
        }
      if (glm::length(dir) < 1e-9) dir = glm::conjugate(fr[0].rot[2]) * (fr[0].pos[2] - fr[0].pos[1]);
      capsule(links_[2], Vec3(0.0), glm::normalize(dir) * (0.30 * r), 0.10 * r);
    }
    for (std::size_t l : {3u, 6u}) capsule(links_[l], Vec3(0.0), childPivot(l + 1), 0.075 * r);
    for (std::size_t l : {4u, 7u}) capsule(links_[l], Vec3(0.0), childPivot(l + 1), 0.06 * r);
    for (std::size_t l : {9u, 12u}) capsule(links_[l], Vec3(0.0), childPivot(l + 1), 0.05 * r);
    for (std::size_t l : {10u, 13u}) capsule(links_[l], Vec3(0.0), childPivot(l + 1), 0.045 * r);
    for (std::size_t l : {11u, 14u}) {
      // Hand: along the forearm, 0.12 L long.
      const Vec3 dir = glm::normalize(meanInFrame(l, [&](std::size_t f) { return 2.0 * fr[f].pos[l] - fr[f].pos[l - 1]; }));
      capsule(links_[l], Vec3(0.0), dir * (0.12 * r), 0.045 * r);
      links_[l].fixedRel = glm::normalize(glm::conjugate(fr[0].rot[l - 1]) * fr[0].rot[l]);
    }
    for (std::size_t l : {5u, 8u}) buildFoot(links_[l], fr, reference);

    // Hinge axes: principal axis of the knee/elbow rotation vectors (in the Bullet link frame).
    for (std::size_t l : {4u, 7u, 10u, 13u}) {
      LinkModel& m = links_[l];
      Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
      std::vector<Vec3> v(F);
      for (std::size_t f = 0; f < F; ++f) {
        const Quat rel = glm::conjugate(fr[f].rot[m.parent]) * fr[f].rot[l];
        v[f] = detail::logQuat(glm::conjugate(m.jointToBody) * rel * m.jointToBody);
        const Eigen::Vector3d e(v[f].x, v[f].y, v[f].z);
        scatter += e * e.transpose();
      }
      Vec3 axis;
      if (scatter.trace() < 1e-10) {
        axis = Vec3(1, 0, 0);
      } else {
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter);
        const Eigen::Vector3d a = es.eigenvectors().col(2);
        axis = glm::normalize(Vec3(a.x(), a.y(), a.z()));
      }
      double mean = 0;
      for (const Vec3& x : v) mean += glm::dot(x, axis);
      if (mean < 0) axis = -axis;
      m.hingeAxis = axis;
      double lo = 1e9, hi = -1e9;
      for (std::size_t f = 0; f < F; ++f) {
        const Quat rel = glm::conjugate(fr[f].rot[m.parent]) * fr[f].rot[l];
        const double a = detail::twistAngle(glm::conjugate(m.jointToBody) * rel * m.jointToBody, axis);
        lo = std::min(lo, a);
        hi = std::max(hi, a);
      }
      const double margin = degToRad(settings_.hingeMarginDeg);
      m.hingeLo = std::min(0.0, lo) - margin;
      m.hingeHi = std::max(degToRad(150.0), hi + margin);
    }
    return {};
  }

  void buildFoot(LinkModel& m, const std::vector<RoleFrames>& fr, std::span<const Pose> reference) {
    const std::size_t l = &m - links_.data();
    std::size_t best = 0;
    for (std::size_t f = 1; f < fr.size(); ++f)
      if (fr[f].pos[l].y < fr[best].pos[l].y) best = f;
    lowestAnkle_[l == kFootLinks[0] ? 0 : 1] = fr[best].pos[l].y;
    const Quat R = fr[best].rot[l];
    const Vec3 down = glm::normalize(glm::conjugate(R) * Vec3(0, -1, 0));
    // Toe direction: the ankle joint's first non-role child (the toes) if any, else the heading forward.
    Vec3 toe(0.0);
    for (int j = 0; j < RT::jointCount(rig()); ++j)
      if (RT::parent(rig(), j) == m.joint && linkOfJoint_[j] < 0 && glm::length(Vec3(RT::restOffset(rig(), j))) > 1e-9) {
        forwardKinematics(rig(), inRig(reference[best]), worldPos_, worldRot_);
        toe = glm::conjugate(R) * (frame_.toCanonical(worldPos_[j]) - fr[best].pos[l]);
        break;
      }
    Vec3 fwd = toe - glm::dot(toe, down) * down;
    double toeLen = glm::length(fwd);
    if (toeLen < 1e-6) {
      const Vec3 right = fr[best].pos[6] - fr[best].pos[3];
      Vec3 f = glm::cross(Vec3(0, 1, 0), Vec3(right.x, 0, right.z));
      fwd = glm::conjugate(R) * glm::normalize(f);
      fwd -= glm::dot(fwd, down) * down;
      toeLen = 0.15 * L_;
    }
    fwd = glm::normalize(fwd);
    const Vec3 up = -down, side = glm::cross(fwd, up);
    // C: columns (fwd, up, side) of the Bullet frame in joint coordinates.
    const glm::dmat3 C(fwd, up, side);
    m.jointToBody = glm::normalize(glm::quat_cast(C));
    const double h = std::max(0.02 * L_, fr[best].pos[l].y - groundY_);
    const double heel = 0.07 * L_, front = toeLen + 0.05 * L_;
    const double len = heel + front, width = 0.11 * L_;
    m.shape = LinkModel::Shape::kBox;
    m.halfExtents = Vec3(0.5 * len, 0.5 * h, 0.5 * width);
    m.comInBody = Vec3(0.5 * (front - heel), -0.5 * h, 0.0);
    const Vec3 e = 2.0 * m.halfExtents;
    m.inertia = Vec3(m.mass * (e.y * e.y + e.z * e.z) / 12.0, m.mass * (e.x * e.x + e.z * e.z) / 12.0, m.mass * (e.x * e.x + e.y * e.y) / 12.0);
  }

  void buildWorld() {
    collisionConfig_ = std::make_unique<btDefaultCollisionConfiguration>();
    dispatcher_ = std::make_unique<btCollisionDispatcher>(collisionConfig_.get());
    broadphase_ = std::make_unique<btDbvtBroadphase>();
    solver_ = std::make_unique<btMultiBodyConstraintSolver>();
    world_ = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(), collisionConfig_.get());
    world_->setGravity(btVector3(0, btScalar(-kGravity), 0));
    btContactSolverInfo& info = world_->getSolverInfo();
    info.m_numIterations = settings_.solverIterations;
    info.m_globalCfm = 0;
    info.m_solverMode &= ~SOLVER_RANDMIZE_ORDER;

    groundShape_ = std::make_unique<btStaticPlaneShape>(btVector3(0, 1, 0), btScalar(groundY_));
    ground_ = std::make_unique<btCollisionObject>();
    ground_->setCollisionShape(groundShape_.get());
    ground_->setFriction(btScalar(settings_.groundFriction));
    ground_->setRestitution(0);
    world_->addCollisionObject(ground_.get(), kGroundGroup, kBodyGroup);

    const LinkModel& base = links_[0];
    body_ = new btMultiBody(static_cast<int>(kLinkCount) - 1, btScalar(base.mass), detail::toBt(base.inertia), false, false);
    body_->setHasSelfCollision(false);
    body_->setLinearDamping(0);
    body_->setAngularDamping(0);
    body_->setUseGyroTerm(true);
    body_->setMaxCoordinateVelocity(btScalar(100));
    for (std::size_t l = 1; l < kLinkCount; ++l) {
      const LinkModel& m = links_[l];
      const LinkModel& p = links_[m.parent];
      const int bl = static_cast<int>(l) - 1, bp = m.parent - 1;
      // Bullet: child frame = parent frame * zeroRot^-1 * q. With zeroRot^-1 = Cp^-1 Cc, q is the joint-frame
      // relative rotation conjugated by Cc (see targetsFromFrames).
      const Quat zeroRot = glm::normalize(glm::conjugate(m.jointToBody) * p.jointToBody);
      const Vec3 parentComToPivot = glm::conjugate(p.jointToBody) * m.pivotInParentJoint - p.comInBody;
      const btVector3 inertia = detail::toBt(m.inertia);
      switch (m.kind) {
        case JointKind::kSpherical:
          body_->setupSpherical(bl, btScalar(m.mass), inertia, bp, detail::toBt(zeroRot), detail::toBt(parentComToPivot), detail::toBt(m.comInBody),
                                true);
          break;
        case JointKind::kRevolute:
          body_->setupRevolute(bl, btScalar(m.mass), inertia, bp, detail::toBt(zeroRot), detail::toBt(m.hingeAxis), detail::toBt(parentComToPivot),
                               detail::toBt(m.comInBody), true);
          break;
        default: {
          const Quat q = glm::normalize(glm::conjugate(m.jointToBody) * m.fixedRel * m.jointToBody);
          const Quat rot = glm::conjugate(glm::normalize(glm::conjugate(zeroRot) * q));  // parent -> this, with the fixed relative rotation
          body_->setupFixed(bl, btScalar(m.mass), inertia, bp, detail::toBt(rot), detail::toBt(parentComToPivot), detail::toBt(m.comInBody), true);
        }
      }
    }
    body_->finalizeMultiDof();
    world_->addMultiBody(body_, kBodyGroup, kGroundGroup);

    colliders_.fill(nullptr);
    for (std::size_t l = 0; l < kLinkCount; ++l) {
      const LinkModel& m = links_[l];
      auto compound = std::make_unique<btCompoundShape>(false, 1);
      btCollisionShape* child = nullptr;
      btTransform local;
      local.setIdentity();
      if (m.shape == LinkModel::Shape::kBox) {
        child = new btBoxShape(detail::toBt(m.halfExtents));
      } else {
        // Centred on the COM (the bone's middle); the rounded ends reach the two joints.
        child = new btCapsuleShape(btScalar(m.radius), btScalar(std::max(0.01 * L_, 2 * m.halfLength - 2 * m.radius)));
      }
      childShapes_.emplace_back(child);
      compound->addChildShape(local, child);
      auto* col = new btMultiBodyLinkCollider(body_, static_cast<int>(l) - 1);
      col->setCollisionShape(compound.get());
      shapes_.push_back(std::move(compound));
      col->setFriction(btScalar(1.0));  // Bullet multiplies frictions: ground 0.9 x 1.0 = 0.9
      col->setRestitution(0);
      col->setActivationState(DISABLE_DEACTIVATION);
      world_->addCollisionObject(col, kBodyGroup, kGroundGroup);
      if (l == 0)
        body_->setBaseCollider(col);
      else
        body_->getLink(static_cast<int>(l) - 1).m_collider = col;
      colliders_[l] = col;
    }
    motorOfLink_.fill(nullptr);
    for (std::size_t l = 1; l < kLinkCount; ++l) {
      const LinkModel& m = links_[l];
      if (m.kind != JointKind::kSpherical && m.kind != JointKind::kRevolute) continue;
      auto* motor = new StablePdJointMotor(body_, static_cast<int>(l) - 1, m.kind == JointKind::kSpherical);
      motor->setGains(btScalar(m.kp), btScalar(m.kd), btScalar(m.maxTorque));
      world_->addMultiBodyConstraint(motor);
      motor->finalizeMultiDof();
      motors_.push_back(motor);
      motorOfLink_[l] = motor;
      if (m.kind == JointKind::kRevolute) motor->setLimits(btScalar(m.hingeLo), btScalar(m.hingeHi));
    }
    if (settings_.residualRoot) {
      // Gains in units of the body: force = M (w^2 e + 2 z w de), torque = M L^2 (wa^2 e + 2 za wa de).
      const double M = totalMass_, I = totalMass_ * L_ * L_;
      const double w = settings_.rootLinearOmega, z = settings_.rootLinearZeta, wa = settings_.rootAngularOmega, za = settings_.rootAngularZeta;
      rootServo_ = std::make_unique<StablePdRootServo>(body_);
      rootServo_->setGains(btScalar(M * w * w), btScalar(2 * z * w * M), btScalar(I * wa * wa), btScalar(2 * za * wa * I),
                           btScalar(settings_.rootMaxForceBodyWeights * M * kGravity),
                           btScalar(settings_.rootMaxTorqueBodyWeights * M * kGravity * L_));
      rootServo_->finalizeMultiDof();
      world_->addMultiBodyConstraint(rootServo_.get());
    }
    treeOmega_.resize(kLinkCount);
    treeVel_.resize(kLinkCount);
    // Rest state: the base at the origin, joints at zero.
    body_->forwardKinematics(scratchQ_, scratchV_);
    body_->updateCollisionObjectWorldTransforms(scratchQ_, scratchV_);
  }

  static constexpr int kGroundGroup = 1 << 6, kBodyGroup = 1 << 7;

  const S* skeleton_;
  RightHandedRig<S> work_;
  PhysicsSettings settings_;
  CanonicalFrame frame_;
  std::array<LinkModel, kLinkCount> links_{};
  std::vector<int> linkOfJoint_;
  std::array<Quat, kLinkCount> restTurn_{};  // per link: the inverse of its joint's world rotation at rest (native axes)
  double L_ = 1.0, totalMass_ = kSpecTotalMass, groundY_ = 0.0, standingHeight_ = 1.0;

  std::unique_ptr<btDefaultCollisionConfiguration> collisionConfig_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<btMultiBodyDynamicsWorld> world_;
  std::unique_ptr<btCollisionShape> groundShape_;
  std::unique_ptr<btCollisionObject> ground_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_, childShapes_;
  btMultiBody* body_ = nullptr;
  std::array<btMultiBodyLinkCollider*, kLinkCount> colliders_{};
  std::vector<StablePdJointMotor*> motors_;
  std::array<StablePdJointMotor*, kLinkCount> motorOfLink_{};
  std::unique_ptr<StablePdRootServo> rootServo_;

  LinkTargets prevTarget_;
  bool havePrevTarget_ = false;
  Vec3 rootComTarget_{0.0}, rootVelTarget_{0.0}, rootOmegaTarget_{0.0};
  Quat rootBodyTarget_{1, 0, 0, 0};
  std::array<bool, 2> footPlanted_{};
  std::array<Vec3, 2> targetAnkle_{};
  std::array<double, 2> lowestAnkle_{};  // world height of each ankle at its lowest in the reference
  Vec3 feetShift_{0.0};                  // followFeet(): the residual's horizontal target offset

  // Scratch (mutable: conversions are logically const).
  mutable Pose rigPose_;  // a left-handed rig's pose, mirrored
  mutable std::vector<Vec3> worldPos_;
  mutable std::vector<Quat> worldRot_;
  mutable RoleFrames frames_, simFrames_;
  mutable btAlignedObjectArray<btVector3> treeOmega_, treeVel_;
  btAlignedObjectArray<btQuaternion> scratchQ_;
  btAlignedObjectArray<btVector3> scratchV_;
};

}  // namespace eemc::physics
