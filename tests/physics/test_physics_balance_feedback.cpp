// Contacts and balance feedback: the feet on the ground and a body lying on it, the residual's
// target following the planted feet, the hips' stance gains and foot placement, and the legs'
// feed-forward torques carrying the limbs against gravity.
#include <memory>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/core/math.hpp>
#include <eemc/offline/sample_motion.hpp>
#include <eemc/physics/balance_feedback.hpp>
#include <eemc/physics/physics_humanoid.hpp>

using namespace eemc;
using namespace eemc::physics;

namespace {

// A world of its own beside the humanoid the body model comes from, with servos and the feedback.
struct Setup {
  BvhClip clip = makeSampleWalk();
  std::vector<Pose> poses = clip.poses();
  std::unique_ptr<PhysicsHumanoid<Skeleton>> humanoid;
  std::unique_ptr<PhysicsWorld> world;
  std::unique_ptr<JointMotors> motors;
  std::unique_ptr<BalanceFeedback> balance;

  explicit Setup(const PhysicsSettings& settings = {}) {
    auto h = PhysicsHumanoid<Skeleton>::create(clip.skeleton, poses, settings);
    REQUIRE(h.ok());
    humanoid = std::move(h).value();
    world = std::make_unique<PhysicsWorld>(humanoid->bodyModel(), settings);
    motors = std::make_unique<JointMotors>(*world, settings);
    balance = std::make_unique<BalanceFeedback>(*world, *motors, settings);
  }
  // The targets of frame f as setTargets() keeps them, the body put there (lifted by `lift`).
  ControlTargets at(std::size_t f, double lift = 0.0) {
    ControlTargets t;
    humanoid->targetsFromPose(poses[f], t.link);
    t.link.rootCom.y += lift;
    t.haveLink = true;
    t.rootCom = t.link.rootCom;
    t.rootBody = t.link.rootBody;
    t.footPlanted = t.link.footPlanted;
    t.ankle = t.link.ankle;
    world->setState(t.link, t.link, 1.0);
    return t;
  }
  // The frame in which the left ankle is lowest (where its foot box was fitted to the ground).
  std::size_t leftFootLowest() const {
    std::size_t best = 0;
    double y = 1e9;
    for (std::size_t f = 0; f < poses.size(); ++f) {
      RoleFrames fr;
      humanoid->roleFrames(poses[f], fr);
      if (fr.pos[5].y < y) {
        y = fr.pos[5].y;
        best = f;
      }
    }
    return best;
  }
};

}  // namespace

TEST_CASE("Physics contacts: a foot at its lowest is on the ground, a lifted body touches nothing, a body lying down does", "[physics]") {
  Setup rig;
  const std::size_t f = rig.leftFootLowest();
  const ControlTargets t = rig.at(f);
  REQUIRE(t.footPlanted[0]);
  rig.world->step(1.0 / 600);
  FootContacts feet = footContacts(*rig.world);
  REQUIRE(feet.points[0] > 0);
  const btVector3 mean = feet.sum[0] / btScalar(feet.points[0]);
  CHECK(mean.y() == Approx(rig.humanoid->groundHeight()).margin(0.006));
  CHECK(glm::length(Vec3(mean.x(), 0, mean.z()) - Vec3(t.ankle[0].x, 0, t.ankle[0].z)) < 0.2);  // under the left ankle
  CHECK_FALSE(nonFootGroundContact(*rig.world));

  rig.at(f, 1.0);
  rig.world->step(1.0 / 600);
  feet = footContacts(*rig.world);
  CHECK(feet.points[0] + feet.points[1] == 0);
  CHECK_FALSE(nonFootGroundContact(*rig.world));

  // The pelvis at the ground's height: the trunk is in it.
  rig.at(f, rig.humanoid->groundHeight() - rig.humanoid->standingPelvisHeight());
  rig.world->step(1.0 / 600);
  CHECK(nonFootGroundContact(*rig.world));
}

TEST_CASE("Physics balance: the residual's target follows the planted feet, low-passed; unplanted feet leave it", "[physics]") {
  Setup rig;
  ControlTargets t = rig.at(0);
  t.footPlanted = {true, false};
  t.ankle[0] = physics::detail::fromBt(rig.world->pivotOf(5)) - Vec3(0.1, 0.3, 0.0);  // the target's ankle 10 cm to the side, 30 cm down
  const double dt = 1.0 / 600;
  rig.balance->followFeet(t, dt);
  CHECK(glm::length(rig.balance->feetShift() - Vec3(0.1 * 20 * dt, 0, 0)) < 1e-9);  // rootFollowsFeetRate 20/s
  for (int i = 0; i < 600; ++i) rig.balance->followFeet(t, dt);
  CHECK(glm::length(rig.balance->feetShift() - Vec3(0.1, 0, 0)) < 1e-6);
  t.footPlanted = {false, false};
  rig.balance->followFeet(t, dt);
  CHECK(glm::length(rig.balance->feetShift() - Vec3(0.1, 0, 0)) < 1e-6);
  rig.balance->reset();
  CHECK(glm::length(rig.balance->feetShift()) == 0);

  PhysicsSettings towed;
  towed.rootFollowsFeetRate = 0;
  Setup still(towed);
  ControlTargets u = still.at(0);
  u.footPlanted = {true, true};
  u.ankle[0] += Vec3(0.5, 0, 0);
  still.balance->followFeet(u, dt);
  CHECK(glm::length(still.balance->feetShift()) == 0);
}

TEST_CASE("Physics balance: a stance hip gets stanceHipGainScale times its gains, a hip whose foot is not down its own", "[physics]") {
  Setup rig;
  ControlTargets t = rig.at(0);
  t.footPlanted = {true, true};
  const BodyModel& body = rig.humanoid->bodyModel();
  FootContacts feet;
  feet.points = {4, 0};  // the left foot down, the right planted by the target but not down yet
  rig.balance->applyBalance(t, feet);
  CHECK(rig.motors->motor(3)->kp() == Approx(3.0 * body.links[3].kp));
  CHECK(rig.motors->motor(3)->maxTorque() == Approx(3.0 * body.links[3].maxTorque));
  CHECK(rig.motors->motor(6)->kp() == Approx(body.links[6].kp));
  // Not down yet: the hip's own target.
  CHECK(physics::detail::rotationAngle(physics::detail::fromBt(rig.motors->motor(6)->targetRotation()),
                                       physics::detail::fromBt(t.link.jointQuat[6])) < 1e-3);

  // Every feedback off: the gains are left alone.
  PhysicsSettings off;
  off.stanceHipPelvisWeight = off.swingThighWorldWeight = 0;
  off.footPlacementPosition = off.footPlacementVelocity = 0;
  Setup bare(off);
  ControlTargets u = bare.at(0);
  u.footPlanted = {true, true};
  bare.motors->motor(3)->setGains(1, 2, 3);
  bare.balance->applyBalance(u, feet);
  CHECK(bare.motors->motor(3)->kp() == 1);
}

TEST_CASE("Physics balance: a swing thigh steps toward where the pelvis is going, at most 0.6 rad", "[physics]") {
  PhysicsSettings velocityOnly;
  velocityOnly.footPlacementPosition = 0;  // the offset term sees the folded joints' centimetres: leave it out
  Setup rig(velocityOnly);
  ControlTargets t = rig.at(0);
  t.footPlanted = {true, false};  // the right leg swings
  FootContacts feet;
  feet.points = {4, 0};
  // Where the right knee goes (world, from the pelvis) for the hip's servo target.
  const LinkModel& hip = rig.humanoid->bodyModel().links[6];
  auto kneeDirection = [&] {
    const Quat q = physics::detail::fromBt(rig.motors->motor(6)->targetRotation());
    const Quat rel = hip.jointToBody * q * glm::conjugate(hip.jointToBody);
    return rig.world->linkFrame(0) * rel * rig.humanoid->bodyModel().links[7].pivotInParentJoint;
  };
  rig.balance->applyBalance(t, feet);
  const Quat plain = physics::detail::fromBt(rig.motors->motor(6)->targetRotation());
  const Vec3 kneePlain = kneeDirection();
  // The body 1 m/s faster forward (+Z) than the target: the thigh turns by footPlacementVelocity x 1 m/s,
  // the knee ahead.
  t.rootVel = physics::detail::fromBt(rig.world->body()->getBaseVel()) - Vec3(0, 0, 1.0);
  rig.balance->applyBalance(t, feet);
  CHECK(physics::detail::rotationAngle(physics::detail::fromBt(rig.motors->motor(6)->targetRotation()), plain) == Approx(0.1).epsilon(1e-3));
  const Vec3 kneeAhead = kneeDirection();
  CHECK(kneeAhead.z - kneePlain.z > 0.5 * 0.1 * glm::length(kneePlain));
  CHECK(std::abs(kneeAhead.x - kneePlain.x) < 0.01);
  t.rootVel = physics::detail::fromBt(rig.world->body()->getBaseVel()) - Vec3(0, 0, 100.0);
  rig.balance->applyBalance(t, feet);
  CHECK(physics::detail::rotationAngle(physics::detail::fromBt(rig.motors->motor(6)->targetRotation()), plain) ==
        Approx(BalanceFeedback::kMaxFootPlacementTurn).epsilon(1e-3));
}

TEST_CASE("Physics balance: leg support carries every limb against gravity; a planted foot lifts the body", "[physics]") {
  Setup rig;
  ControlTargets t = rig.at(0, 1.0);  // in the air, lying on its side: the limbs across gravity
  t.link.rootBody = glm::normalize(axisAngle(Vec3(0, 0, 1), 0.5 * kPi) * t.link.rootBody);
  rig.world->setState(t.link, t.link, 1.0);
  const BodyModel& body = rig.humanoid->bodyModel();
  rig.balance->applyLegSupport(t, FootContacts{});
  btMultiBody* mb = rig.world->body();
  // The left elbow (a hinge) holds up the forearm and hand: the moment of their weight about it.
  btVector3 moment(0, 0, 0);
  for (std::size_t l : {10u, 11u})
    moment += (rig.world->collider(l)->getWorldTransform().getOrigin() - rig.world->pivotOf(10))
                  .cross(btVector3(0, btScalar(body.links[l].mass * kGravity), 0));
  const btVector3 axis = rig.world->collider(10)->getWorldTransform().getBasis() * physics::detail::toBt(body.links[10].hingeAxis);
  CHECK(mb->getJointTorque(9) == Approx(moment.dot(axis)).margin(1e-3));
  CHECK(std::abs(mb->getJointTorque(9)) > 0.01);
  // Every joint within its torque limit.
  for (std::size_t l = 1; l < kLinkCount; ++l) {
    if (kLinkKinds[l] == JointKind::kFixed) continue;
    const btScalar* tau = mb->getJointTorqueMultiDof(static_cast<int>(l) - 1);
    for (int k = 0; k < (kLinkKinds[l] == JointKind::kSpherical ? 3 : 1); ++k) CHECK(std::abs(tau[k]) <= body.links[l].maxTorque * (1 + 1e-6));
  }
  // A planted foot on the ground adds the body's weight through that leg: the knee's torque changes.
  const btScalar kneeInAir = mb->getJointTorque(3);
  mb->clearForcesAndTorques();
  t.footPlanted = {true, false};
  FootContacts feet;
  feet.points = {1, 0};
  feet.sum[0] = rig.world->pivotOf(5) + btVector3(0, -0.08f, 0.05f);
  rig.balance->applyLegSupport(t, feet);
  CHECK(std::abs(mb->getJointTorque(3) - kneeInAir) > 1.0);
}
