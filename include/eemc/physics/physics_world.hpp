#pragma once
// PhysicsWorld: the physics character's Bullet side (docs/physics.md, The humanoid). A
// btMultiBodyDynamicsWorld (gravity kGravity, PhysicsSettings::solverIterations, no random solver
// order), a ground plane at the body model's ground height with PhysicsSettings::groundFriction, and
// the body model as one btMultiBody: the pelvis the floating base, spherical, revolute and fixed
// joints, a collider per link (a capsule, or a box for a foot) that collides only with the ground.
// The joint servos (joint_motors.hpp) are constraints added on top.
#include <algorithm>
#include <array>
#include <cstddef>
#include <memory>
#include <vector>

#include <eemc/core/math.hpp>
#include <eemc/physics/body_model.hpp>
#include <eemc/physics/physics_math.hpp>
#include <eemc/physics/physics_settings.hpp>

#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

namespace eemc::physics {

// Link states for observations: world COM positions, orientations (Bullet link frames), velocities.
struct LinkState {
  std::array<Vec3, kLinkCount> pos, vel, omega;
  std::array<Quat, kLinkCount> rot;
};

class PhysicsWorld {
 public:
  // `body` must outlive the world. The body starts at the origin with its joints at zero once
  // updateTransforms() has run (after the servos are added).
  PhysicsWorld(const BodyModel& body, const PhysicsSettings& settings) : model_(&body) {
    makeWorld(settings);
    makeBody();
    makeColliders();
    treeOmega_.resize(kLinkCount);
    treeVel_.resize(kLinkCount);
  }
  PhysicsWorld(const BodyModel&& body, const PhysicsSettings& settings) = delete;
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;
  ~PhysicsWorld() {
    for (auto* c : colliders_) {
      world_->removeCollisionObject(c);
      delete c;
    }
    world_->removeMultiBody(body_);
    delete body_;
    world_->removeCollisionObject(ground_.get());
  }

  const BodyModel& model() const { return *model_; }
  btMultiBodyDynamicsWorld* world() { return world_.get(); }
  const btMultiBodyDynamicsWorld* world() const { return world_.get(); }
  btMultiBody* body() const { return body_; }
  btDispatcher* dispatcher() const { return dispatcher_.get(); }  // the contact manifolds
  const btCollisionObject* ground() const { return ground_.get(); }
  const btMultiBodyLinkCollider* collider(std::size_t l) const { return colliders_[l]; }

  // One Bullet step of dt seconds.
  void step(double dt) { world_->stepSimulation(btScalar(dt), 0, btScalar(dt)); }
  // The links' and colliders' world transforms from the joint state (after setting it by hand).
  void updateTransforms() {
    body_->forwardKinematics(scratchQ_, scratchV_);
    body_->updateCollisionObjectWorldTransforms(scratchQ_, scratchV_);
  }
  // Puts the body at the joint coordinates of `a` with the velocities of moving to `b` in dt seconds.
  void setState(const LinkTargets& a, const LinkTargets& b, double dt) {
    body_->setBasePos(detail::toBt(a.rootCom));
    body_->setWorldToBaseRot(detail::toBt(glm::conjugate(a.rootBody)));
    body_->setBaseVel(detail::toBt((b.rootCom - a.rootCom) / dt));
    body_->setBaseOmega(detail::toBt(detail::logQuat(b.rootBody * glm::conjugate(a.rootBody)) / dt));
    for (std::size_t l = 1; l < kLinkCount; ++l) {
      const int bl = static_cast<int>(l) - 1;
      const LinkModel& m = model_->links[l];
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
    updateTransforms();
  }

  // The simulated world rotation of link l's frame (the role joint's, rest turn taken out).
  Quat linkFrame(std::size_t l) const {
    return glm::normalize(detail::fromBt(colliders_[l]->getWorldTransform().getRotation()) * glm::conjugate(model_->links[l].jointToBody));
  }
  // The world position of link l's joint (the base: its COM).
  btVector3 pivotOf(std::size_t l) const {
    const btTransform& tr = colliders_[l]->getWorldTransform();
    return l == 0 ? tr.getOrigin() : tr * (-body_->getLink(static_cast<int>(l) - 1).m_dVector);
  }
  // The body a contact manifold pairs with the ground; nullptr when the ground is not in it.
  const btCollisionObject* groundPartner(const btPersistentManifold* m) const {
    if (m->getBody0() == ground_.get()) return m->getBody1();
    return m->getBody1() == ground_.get() ? m->getBody0() : nullptr;
  }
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
  static constexpr int kGroundGroup = 1 << 6, kBodyGroup = 1 << 7;

  void makeWorld(const PhysicsSettings& settings) {
    collisionConfig_ = std::make_unique<btDefaultCollisionConfiguration>();
    dispatcher_ = std::make_unique<btCollisionDispatcher>(collisionConfig_.get());
    broadphase_ = std::make_unique<btDbvtBroadphase>();
    solver_ = std::make_unique<btMultiBodyConstraintSolver>();
    world_ = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(), collisionConfig_.get());
    world_->setGravity(btVector3(0, btScalar(-kGravity), 0));
    btContactSolverInfo& info = world_->getSolverInfo();
    info.m_numIterations = settings.solverIterations;
    info.m_globalCfm = 0;
    info.m_solverMode &= ~SOLVER_RANDMIZE_ORDER;

    groundShape_ = std::make_unique<btStaticPlaneShape>(btVector3(0, 1, 0), btScalar(model_->groundY));
    ground_ = std::make_unique<btCollisionObject>();
    ground_->setCollisionShape(groundShape_.get());
    ground_->setFriction(btScalar(settings.groundFriction));
    ground_->setRestitution(0);
    world_->addCollisionObject(ground_.get(), kGroundGroup, kBodyGroup);
  }

  void makeBody() {
    const LinkModel& base = model_->links[0];
    body_ = new btMultiBody(static_cast<int>(kLinkCount) - 1, btScalar(base.mass), detail::toBt(base.inertia), false, false);
    body_->setHasSelfCollision(false);
    body_->setLinearDamping(0);
    body_->setAngularDamping(0);
    body_->setUseGyroTerm(true);
    body_->setMaxCoordinateVelocity(btScalar(100));
    for (std::size_t l = 1; l < kLinkCount; ++l) {
      const LinkModel& m = model_->links[l];
      const LinkModel& p = model_->links[m.parent];
      const int bl = static_cast<int>(l) - 1, bp = m.parent - 1;
      // Bullet: child frame = parent frame * zeroRot^-1 * q. With zeroRot^-1 = Cp^-1 Cc, q is the joint-frame
      // relative rotation conjugated by Cc (see linkTargetsFromFrames).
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
  }

  void makeColliders() {
    colliders_.fill(nullptr);
    for (std::size_t l = 0; l < kLinkCount; ++l) {
      const LinkModel& m = model_->links[l];
      auto compound = std::make_unique<btCompoundShape>(false, 1);
      btCollisionShape* child = nullptr;
      btTransform local;
      local.setIdentity();
      if (m.shape == LinkModel::Shape::kBox) {
        child = new btBoxShape(detail::toBt(m.halfExtents));
      } else {
        // Centred on the COM (the bone's middle); the rounded ends reach the two joints.
        child = new btCapsuleShape(btScalar(m.radius), btScalar(std::max(0.01 * model_->bodyScale, 2 * m.halfLength - 2 * m.radius)));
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
  }

  const BodyModel* model_;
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
  mutable btAlignedObjectArray<btVector3> treeOmega_, treeVel_;
  btAlignedObjectArray<btQuaternion> scratchQ_;
  btAlignedObjectArray<btVector3> scratchV_;
};

}  // namespace eemc::physics
