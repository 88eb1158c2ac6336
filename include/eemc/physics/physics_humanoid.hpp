#pragma once
// PhysicsHumanoid: a Bullet (btMultiBody, Featherstone) humanoid built from any role-mapped rig
// (docs/physics.md; docs/method.md, Physics). It composes the physics headers: the links on the rig
// (link_frames.hpp), the body model fitted to a reference motion (body_model.hpp), the Bullet world
// with the ground and the body (physics_world.hpp), the joint servos and the residual root support
// (joint_motors.hpp), and the contacts and balance feedback (balance_feedback.hpp).
//
// Every actuated joint is driven by an implicit (stable) PD servo (stable_pd.hpp) toward the target's
// pose and velocity, with the original's gains and torque limits scaled to the character. Balance
// feedback retargets the hips (a stance hip holds the pelvis, a swing thigh places the foot);
// feed-forward torques carry the limbs against gravity and put the body's weight through the planted
// legs; a light residual PD force and torque on the pelvis (reported, capped by a setting) helps, its
// horizontal target following the planted feet. Everything runs in EEMC's canonical frame (Y up, metres).
#include <cmath>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <eemc/core/math.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/core/result.hpp>
#include <eemc/core/skeleton_traits.hpp>
#include <eemc/physics/balance_feedback.hpp>
#include <eemc/physics/body_model.hpp>
#include <eemc/physics/joint_motors.hpp>
#include <eemc/physics/link_frames.hpp>
#include <eemc/physics/physics_math.hpp>
#include <eemc/physics/physics_settings.hpp>
#include <eemc/physics/physics_world.hpp>

namespace eemc::physics {

struct SubstepReport {
  double residualForce = 0, residualTorque = 0;  // N, N m
  Vec3 force{0.0}, torque{0.0};                  // world
  bool nonFootContact = false;
};

// S: any rig with SkeletonTraits (skeleton_traits.hpp): bind rotations, up axis, units and handedness
// are the rig's own; poses in and out are the rig's.
template <HumanoidSkeleton S>
class PhysicsHumanoid {
 public:
  // What the humanoid measures the rig on: the rig, or its right-handed view (right_handed_view.hpp).
  using Rig = typename LinkFrames<S>::Rig;

  // `reference`: poses of the motion to be tracked (geometry, hinge axes and the feet are fitted to it).
  // `skeleton` must outlive the humanoid.
  static Result<std::unique_ptr<PhysicsHumanoid>> create(const S& skeleton, std::span<const Pose> reference, const PhysicsSettings& settings = {}) {
    if (auto st = validateSkeleton(skeleton); !st) return makeError(st.error().code, "physics: " + st.error().message);
    if (reference.empty()) return makeError(ErrorCode::kInvalidArgument, "physics: the reference motion has no frames");
    if (auto st = validatePhysicsSettings(settings); !st) return st.error();
    for (std::size_t f = 0; f < reference.size(); ++f)
      if (auto st = validatePose(skeleton, reference[f].translations, reference[f].rotations); !st)
        return makeError(ErrorCode::kInvalidArgument, "physics: reference frame " + std::to_string(f) + ": " + st.error().message);
    std::unique_ptr<PhysicsHumanoid> h(new PhysicsHumanoid(skeleton, settings));
    if (auto st = h->build(reference); !st) return st.error();
    return h;
  }
  static Result<std::unique_ptr<PhysicsHumanoid>> create(const S&& skeleton, std::span<const Pose> reference,
                                                         const PhysicsSettings& settings = {}) = delete;

  PhysicsHumanoid(const PhysicsHumanoid&) = delete;
  PhysicsHumanoid& operator=(const PhysicsHumanoid&) = delete;

  const S& skeleton() const { return frames_.skeleton(); }
  const PhysicsSettings& settings() const { return settings_; }
  const BodyModel& bodyModel() const { return model_; }
  const LinkModel& link(std::size_t l) const { return model_.links[l]; }
  double totalMass() const { return model_.totalMass; }
  double bodyScale() const { return model_.bodyScale; }
  double groundHeight() const { return model_.groundY; }
  double controlDt() const { return 1.0 / settings_.controlHz; }
  double substepDt() const { return controlDt() / settings_.substeps; }
  // Mean pelvis height above the ground in the reference (the "standing height").
  double standingPelvisHeight() const { return model_.standingHeight; }
  btMultiBody* multiBody() { return world_->body(); }
  btMultiBodyDynamicsWorld* world() { return world_->world(); }

  // --- conversions between poses and link terms -------------------------------------------

  void roleFrames(const Pose& pose, RoleFrames& out) const { frames_.roleFrames(pose, out); }

  void targetsFromPose(const Pose& pose, LinkTargets& t) const {
    roleFrames(pose, poseFrames_);
    targetsFromFrames(poseFrames_, t);
  }
  void targetsFromFrames(const RoleFrames& fr, LinkTargets& t) const { linkTargetsFromFrames(model_, fr, t); }

  // Joint-frame rotations of the simulated links (relative to their parent link) and the pelvis.
  void simulatedFrames(RoleFrames& fr) const {
    for (std::size_t l = 0; l < kLinkCount; ++l) {
      const btTransform& tr = world_->collider(l)->getWorldTransform();
      fr.rot[l] = simulatedLinkFrame(l);
      fr.pos[l] = detail::fromBt(tr.getOrigin()) - detail::fromBt(tr.getRotation()) * model_.links[l].comInBody;
    }
  }
  // The simulated world rotation of link l's frame (the role joint's, rest turn taken out).
  Quat simulatedLinkFrame(std::size_t l) const { return world_->linkFrame(l); }

  // Writes a skeleton pose with the given role-joint frames: role joints get the rotations of
  // `frames` (fixed links keep `base`'s), every other joint keeps `base`'s local values, and the root
  // translation moves so that the pelvis lands on frames.pos[0]. `out` may alias `base`.
  void poseFromFrames(const Pose& base, const RoleFrames& fr, Pose& out) const { frames_.poseFromFrames(base, fr, out); }
  // poseFromFrames() on a pose of the working rig.
  void poseFromFramesInRig(const Pose& base, const RoleFrames& fr, Pose& out) const { frames_.poseFromFramesInRig(base, fr, out); }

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
    world_->setState(a, b, dt);
    targets_.link = b;
    targets_.haveLink = false;
    balance_->reset();
  }

  // Sets the PD targets (and the residual root target) for the next control step.
  void setTargets(const LinkTargets& t) {
    const double dtc = controlDt();
    motors_->setTargets(t, targets_.link, settings_.targetVelocity && targets_.haveLink, dtc);
    if (targets_.haveLink) {
      targets_.rootVel = (t.rootCom - targets_.link.rootCom) / dtc;
      targets_.rootOmega = detail::logQuat(t.rootBody * glm::conjugate(targets_.link.rootBody)) / dtc;
    } else {
      targets_.rootVel = detail::fromBt(world_->body()->getBaseVel());
      targets_.rootOmega = detail::fromBt(world_->body()->getBaseOmega());
    }
    targets_.rootCom = t.rootCom;
    targets_.rootBody = t.rootBody;
    targets_.footPlanted = t.footPlanted;
    targets_.ankle = t.ankle;
    targets_.link = t;
    targets_.haveLink = true;
  }

  // One substep of substepDt(): residual root force, balance feedback, leg support, Bullet step,
  // contact check.
  SubstepReport substep() {
    SubstepReport r;
    balance_->followFeet(targets_, substepDt());
    StablePdRootServo* root = motors_->rootServo();
    if (root)
      root->setTarget(detail::toBt(targets_.rootCom + balance_->feetShift()), detail::toBt(targets_.rootVel), detail::toBt(targets_.rootBody),
                      detail::toBt(targets_.rootOmega));
    const FootContacts feet = footContacts();
    balance_->applyBalance(targets_, feet);
    if (settings_.legSupport) balance_->applyLegSupport(targets_, feet);
    world_->step(substepDt());
    r.nonFootContact = nonFootGroundContact();
    if (root) {
      btVector3 f, t;
      root->lastForceTorque(f, t);
      r.residualForce = f.length();
      r.residualTorque = t.length();
      r.force = detail::fromBt(f);
      r.torque = detail::fromBt(t);
    }
    return r;
  }

  // --- the simulated state ----------------------------------------------------------------

  FootContacts footContacts() const { return physics::footContacts(*world_); }
  bool nonFootGroundContact() const { return physics::nonFootGroundContact(*world_); }
  // The world position of link l's joint (the base: its COM).
  btVector3 pivotOf(std::size_t l) const { return world_->pivotOf(l); }
  double pelvisHeight() const { return detail::fromBt(world_->collider(0)->getWorldTransform().getOrigin()).y - model_.groundY; }
  void linkStates(LinkState& s) const { world_->linkStates(s); }

 private:
  PhysicsHumanoid(const S& skeleton, const PhysicsSettings& settings) : frames_(skeleton), settings_(settings) {}

  // The links on the rig, the body model fitted to the reference, then the world and its servos; the
  // body at rest (the base at the origin, joints at zero).
  Status build(std::span<const Pose> reference) {
    if (auto st = frames_.mapRoles(); !st) return st;
    std::vector<RoleFrames> fr(reference.size());
    for (std::size_t f = 0; f < reference.size(); ++f) roleFrames(reference[f], fr[f]);
    const typename LinkFrames<S>::ChildJoints children(frames_, reference);
    auto model = fitBodyModel(frames_.joints(), fr, frames_.restBodyScale(), settings_, children);
    if (!model) return model.error();
    model_ = std::move(model).value();
    world_ = std::make_unique<PhysicsWorld>(model_, settings_);
    motors_ = std::make_unique<JointMotors>(*world_, settings_);
    balance_ = std::make_unique<BalanceFeedback>(*world_, *motors_, settings_);
    world_->updateTransforms();
    return {};
  }

  LinkFrames<S> frames_;
  PhysicsSettings settings_;
  BodyModel model_;
  // Declared in build order: destroyed the other way round (the servos leave the world first).
  std::unique_ptr<PhysicsWorld> world_;
  std::unique_ptr<JointMotors> motors_;
  std::unique_ptr<BalanceFeedback> balance_;
  ControlTargets targets_;

  // Scratch (mutable: conversions are logically const).
  mutable RoleFrames poseFrames_, simFrames_;
};

}  // namespace eemc::physics
