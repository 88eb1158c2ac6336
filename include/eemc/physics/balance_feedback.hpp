#pragma once
// Contacts and balance feedback of the physics character (docs/physics.md, Balance): which links touch
// the ground, and what the character does with it every substep.
//  * The hips (after SIMBICON): a stance hip holds the pelvis toward the target's world orientation
//    against its planted thigh, a swing thigh keeps the target's world orientation and is turned to
//    step where the pelvis's offset from the stance ankle and its velocity say it must.
//  * Leg support: feed-forward joint torques carry every limb against gravity and put the body's
//    weight through the planted legs.
//  * The residual root's horizontal target follows the planted feet.
#include <algorithm>
#include <array>
#include <cstddef>

#include <eemc/core/math.hpp>
#include <eemc/physics/body_model.hpp>
#include <eemc/physics/joint_motors.hpp>
#include <eemc/physics/physics_math.hpp>
#include <eemc/physics/physics_settings.hpp>
#include <eemc/physics/physics_world.hpp>

namespace eemc::physics {

// The ground contacts of each foot (left, right): how many points touch, and their sum (world).
struct FootContacts {
  std::array<int, 2> points{0, 0};
  std::array<btVector3, 2> sum{btVector3(0, 0, 0), btVector3(0, 0, 0)};
};

// The feet's contact points with the ground, those within 5 mm of it.
inline FootContacts footContacts(const PhysicsWorld& w) {
  FootContacts feet;
  btDispatcher* d = w.dispatcher();
  for (int i = 0; i < d->getNumManifolds(); ++i) {
    const btPersistentManifold* m = d->getManifoldByIndexInternal(i);
    const btCollisionObject* other = w.groundPartner(m);
    const bool groundFirst = m->getBody0() == w.ground();
    for (int side = 0; side < 2; ++side) {
      if (other != w.collider(kFootLinks[side])) continue;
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

// Whether a link other than a foot is on the ground (within 2 mm of it): the fall test's contact.
inline bool nonFootGroundContact(const PhysicsWorld& w) {
  btDispatcher* d = w.dispatcher();
  for (int i = 0; i < d->getNumManifolds(); ++i) {
    const btPersistentManifold* m = d->getManifoldByIndexInternal(i);
    const btCollisionObject* other = w.groundPartner(m);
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

// What a control step aims at (PhysicsHumanoid::setTargets): the latest link targets (the next
// step's velocities start from them), the root's COM, velocities and orientation, and the target's
// planted feet and ankles.
struct ControlTargets {
  LinkTargets link;
  bool haveLink = false;  // whether `link` holds a previous control step's targets
  Vec3 rootCom{0.0}, rootVel{0.0}, rootOmega{0.0};
  Quat rootBody{1, 0, 0, 0};
  std::array<bool, 2> footPlanted{};
  std::array<Vec3, 2> ankle{};
};

class BalanceFeedback {
 public:
  // At most this turn of a swing thigh for foot placement (rad).
  static constexpr double kMaxFootPlacementTurn = 0.6;

  // `world` and `motors` must outlive the feedback.
  BalanceFeedback(PhysicsWorld& world, JointMotors& motors, const PhysicsSettings& settings)
      : world_(&world), motors_(&motors), settings_(settings) {}

  // The residual root's horizontal target offset (followFeet).
  const Vec3& feetShift() const { return feetShift_; }
  void reset() { feetShift_ = Vec3(0.0); }

  // Where the planted feet put the root: the mean horizontal offset of the simulated planted ankles
  // from the target's, low-passed over dt seconds (PhysicsSettings::rootFollowsFeetRate).
  void followFeet(const ControlTargets& t, double dt) {
    if (!(settings_.rootFollowsFeetRate > 0)) return;
    Vec3 sum(0.0);
    int n = 0;
    for (int side = 0; side < 2; ++side) {
      if (!t.footPlanted[side]) continue;
      sum += detail::fromBt(world_->pivotOf(kFootLinks[side])) - t.ankle[side];
      ++n;
    }
    if (n == 0) return;
    Vec3 want = sum / double(n);
    want.y = 0.0;
    feetShift_ += (want - feetShift_) * std::min(1.0, settings_.rootFollowsFeetRate * dt);
  }

  // The hips' servo gains and targets for the next substep (PhysicsSettings, balance).
  void applyBalance(const ControlTargets& t, const FootContacts& feet) {
    const double hold = settings_.stanceHipPelvisWeight;
    if (hold <= 0 && settings_.swingThighWorldWeight <= 0 && settings_.footPlacementPosition == 0 && settings_.footPlacementVelocity == 0) return;
    const Quat pelvisNow = world_->linkFrame(0);
    const Quat pelvisWant = glm::normalize(t.rootBody * glm::conjugate(world_->model().links[0].jointToBody));
    for (int side = 0; side < 2; ++side) {
      const std::size_t hip = kLegLinks[side][0];
      const bool stance = t.footPlanted[side] && feet.points[side] > 0;
      StablePdJointMotor* motor = motors_->motor(hip);
      const LinkModel& m = world_->model().links[hip];
      const double k = stance && hold > 0 ? settings_.stanceHipGainScale : 1.0;
      motor->setGains(btScalar(m.kp * k), btScalar(m.kd * k), btScalar(m.maxTorque * k));
      const Quat target = t.link.relative[hip];
      Quat rel = target;  // planted by the target but not down yet: the hip's own target
      if (stance) {
        rel = glm::normalize(glm::slerp(target, glm::normalize(glm::conjugate(pelvisWant) * world_->linkFrame(hip)), hold));
      } else if (!t.footPlanted[side]) {
        rel = glm::normalize(glm::conjugate(pelvisNow) * swingThigh(t, side, pelvisNow, pelvisWant, target));
      }
      motor->setTarget(detail::toBt(glm::normalize(glm::conjugate(m.jointToBody) * rel * m.jointToBody)));
    }
  }

  // Feed-forward joint torques for the next substep (PhysicsSettings::legSupport).
  void applyLegSupport(const ControlTargets& t, const FootContacts& feet) {
    const BodyModel& body = world_->model();
    std::array<btVector3, kLinkCount> pivot, torque;  // torque: world, each joint on its child
    gravityTorques(pivot, torque);
    // A foot touching the ground pushes only where the target plants it: a swing foot that scrapes the
    // floor would otherwise be pressed into it.
    std::array<btVector3, 2> contact{};
    std::array<int, 2> touching{0, 0};
    for (int side = 0; side < 2; ++side)
      if (t.footPlanted[side]) {
        touching[side] = feet.points[side];
        contact[side] = feet.sum[side];
      }
    if (touching[0] + touching[1] > 0) supportTorques(t, pivot, contact, touching, torque);
    btMultiBody* mb = world_->body();
    for (std::size_t l = 1; l < kLinkCount; ++l) {
      const LinkModel& m = body.links[l];
      if (m.kind != JointKind::kSpherical && m.kind != JointKind::kRevolute) continue;
      const int bl = static_cast<int>(l) - 1;
      // A joint's dofs are its child's frame axes; each stays within the joint's torque limit.
      const btVector3 local = world_->collider(l)->getWorldTransform().getBasis().transpose() * torque[l];
      const btScalar lim = btScalar(m.maxTorque);
      if (m.kind == JointKind::kSpherical)
        for (int k = 0; k < 3; ++k) mb->addJointTorqueMultiDof(bl, k, btMax(-lim, btMin(lim, local[k])));
      else
        mb->addJointTorque(bl, btMax(-lim, btMin(lim, local.dot(detail::toBt(m.hingeAxis)))));
    }
  }

 private:
  // A swing thigh's world orientation: the target's (swingThighWorldWeight) rather than the pelvis's
  // tilt, turned to step toward c_d (d - d*) + c_v (v - v*) (footPlacementPosition, footPlacementVelocity).
  Quat swingThigh(const ControlTargets& t, int side, const Quat& pelvisNow, const Quat& pelvisWant, const Quat& target) const {
    const double cd = settings_.footPlacementPosition, cv = settings_.footPlacementVelocity;
    Quat thigh = glm::normalize(glm::slerp(pelvisNow * target, pelvisWant * target, settings_.swingThighWorldWeight));
    if (cd == 0 && cv == 0) return thigh;
    const int other = 1 - side;
    const Vec3 p = detail::fromBt(world_->body()->getBasePos()), v = detail::fromBt(world_->body()->getBaseVel());
    const Vec3 offset = (p - detail::fromBt(world_->pivotOf(kFootLinks[other]))) - (t.rootCom + feetShift_ - t.ankle[other]);
    Vec3 e = cd * offset + cv * (v - t.rootVel);
    e.y = 0.0;
    const double a = glm::length(e);
    if (a > 1e-9) thigh = glm::normalize(axisAngle(glm::normalize(glm::cross(e, Vec3(0, 1, 0))), std::min(a, kMaxFootPlacementTurn)) * thigh);
    return thigh;
  }

  // Every joint carrying its subtree against gravity: the joints' world positions and their torques.
  void gravityTorques(std::array<btVector3, kLinkCount>& pivot, std::array<btVector3, kLinkCount>& torque) const {
    const btVector3 up(0, btScalar(kGravity), 0);
    std::array<btVector3, kLinkCount> moment;  // mass times COM, summed over the link's subtree
    std::array<btScalar, kLinkCount> mass;
    for (std::size_t l = 0; l < kLinkCount; ++l) {
      pivot[l] = world_->pivotOf(l);
      mass[l] = btScalar(world_->model().links[l].mass);
      moment[l] = world_->collider(l)->getWorldTransform().getOrigin() * mass[l];
    }
    for (std::size_t l = kLinkCount - 1; l >= 1; --l) {  // parents come first in the link order
      mass[kLinkParents[l]] += mass[l];
      moment[kLinkParents[l]] += moment[l];
    }
    for (std::size_t l = 1; l < kLinkCount; ++l) torque[l] = (moment[l] - pivot[l] * mass[l]).cross(up);
  }

  // The planted legs lifting the body: G = M (g + w^2 (y* - y) + 2 z w (v* - v)) shared between the
  // touching feet, the one nearer under the pelvis carrying more, as the legs' joint torques.
  void supportTorques(const ControlTargets& t, const std::array<btVector3, kLinkCount>& pivot, std::array<btVector3, 2>& contact,
                      const std::array<int, 2>& touching, std::array<btVector3, kLinkCount>& torque) const {
    const btScalar M = btScalar(world_->model().totalMass), w = btScalar(settings_.legSupportOmega), z = btScalar(settings_.legSupportZeta);
    const btVector3 p = world_->body()->getBasePos(), v = world_->body()->getBaseVel();
    const btScalar lift = M * (btScalar(kGravity) + w * w * (btScalar(t.rootCom.y) - p.y()) + 2 * z * w * (btScalar(t.rootVel.y) - v.y()));
    const btVector3 G(0, btMax(btScalar(0), lift), 0);
    std::array<btScalar, 2> share{0, 0};
    for (int side = 0; side < 2; ++side) {
      if (!touching[side]) continue;
      contact[side] /= btScalar(touching[side]);
      btVector3 dxz = contact[side] - p;
      dxz.setY(0);
      share[side] = btScalar(1) / (btScalar(0.05 * world_->model().bodyScale) + dxz.length());
    }
    const btScalar total = share[0] + share[1];
    for (int side = 0; side < 2; ++side)
      if (touching[side])
        for (std::size_t l : kLegLinks[side]) torque[l] += (pivot[l] - contact[side]).cross(G * (share[side] / total));
  }

  PhysicsWorld* world_;
  JointMotors* motors_;
  PhysicsSettings settings_;
  Vec3 feetShift_{0.0};
};

}  // namespace eemc::physics
