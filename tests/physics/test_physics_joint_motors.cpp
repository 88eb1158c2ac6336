// The physics character's servos: a stable PD motor with the body model's gains on every actuated
// joint and the residual root servo, the body driven to its targets, and hinges held in their limits.
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/core/math.hpp>
#include <eemc/offline/sample_motion.hpp>
#include <eemc/physics/joint_motors.hpp>
#include <eemc/physics/physics_humanoid.hpp>

using namespace eemc;
using namespace eemc::physics;

TEST_CASE("Physics joint motors: one per spherical and revolute joint with the body's gains, the root servo on request", "[physics]") {
  const BvhClip clip = makeSampleWalk();
  const std::vector<Pose> poses = clip.poses();
  auto h = PhysicsHumanoid<Skeleton>::create(clip.skeleton, poses);
  REQUIRE(h.ok());
  const BodyModel& body = (*h)->bodyModel();
  PhysicsWorld w(body, PhysicsSettings{});
  {
    JointMotors motors(w, PhysicsSettings{});
    int actuated = 0;
    for (std::size_t l = 0; l < kLinkCount; ++l) {
      INFO("link " << l);
      const bool driven = kLinkKinds[l] == JointKind::kSpherical || kLinkKinds[l] == JointKind::kRevolute;
      REQUIRE((motors.motor(l) != nullptr) == driven);
      if (!driven) continue;
      ++actuated;
      CHECK(motors.motor(l)->kp() == Approx(body.links[l].kp));
      CHECK(motors.motor(l)->kd() == Approx(body.links[l].kd));
      CHECK(motors.motor(l)->maxTorque() == Approx(body.links[l].maxTorque));
    }
    CHECK(actuated == 12);
    REQUIRE(motors.rootServo() != nullptr);
    CHECK(w.world()->getNumMultiBodyConstraints() == 13);
  }
  CHECK(w.world()->getNumMultiBodyConstraints() == 0);  // gone with the motors
  PhysicsSettings noRoot;
  noRoot.residualRoot = false;
  JointMotors bare(w, noRoot);
  CHECK(bare.rootServo() == nullptr);
  CHECK(w.world()->getNumMultiBodyConstraints() == 12);
}

TEST_CASE("Physics joint motors: the servos turn the joints to their targets, a hinge stops at its limit", "[physics]") {
  const BvhClip clip = makeSampleWalk();
  const std::vector<Pose> poses = clip.poses();
  auto h = PhysicsHumanoid<Skeleton>::create(clip.skeleton, poses);
  REQUIRE(h.ok());
  const BodyModel& body = (*h)->bodyModel();
  PhysicsWorld w(body, PhysicsSettings{});
  JointMotors motors(w, PhysicsSettings{});
  LinkTargets a;
  (*h)->targetsFromPose(poses[0], a);
  a.rootCom.y += 3.0;  // in the air: no contacts, the root servo holds the pelvis
  w.setState(a, a, 1.0);
  LinkTargets t = a;
  t.hingeAngle[4] = 0.8;  // left knee
  t.hingeAngle[7] = 3.0;  // right knee, past its limit
  const Quat hip = axisAngle(glm::normalize(Vec3(1, 0.2, 0)), 0.5);
  t.jointQuat[3] = physics::detail::toBt(hip);  // left hip
  motors.setTargets(t, a, false, 1.0 / 30);
  motors.rootServo()->setTarget(physics::detail::toBt(a.rootCom), btVector3(0, 0, 0), physics::detail::toBt(a.rootBody), btVector3(0, 0, 0));
  for (int i = 0; i < 600; ++i) w.step(1.0 / 600);
  CHECK(w.body()->getJointPos(3) == Approx(0.8).margin(0.05));
  const double hi = body.links[7].hingeHi;
  CHECK(w.body()->getJointPos(6) < hi + 0.02);
  CHECK(w.body()->getJointPos(6) > hi - 0.1);
  const btScalar* q = w.body()->getJointPosMultiDof(2);
  CHECK(physics::detail::rotationAngle(physics::detail::fromBt(btQuaternion(q[0], q[1], q[2], q[3])), hip) < 0.05);
  // Aiming at a moving target: the motors carry its velocity (the change from the previous targets).
  LinkTargets next = t;
  next.hingeAngle[4] = 0.9;
  next.jointQuat[3] = physics::detail::toBt(axisAngle(Vec3(0, 0, 1), 0.05) * hip);
  motors.setTargets(next, t, true, 0.1);
  CHECK(motors.motor(4)->targetAngle() == Approx(0.9));
  CHECK(motors.motor(4)->targetVelocity().x() == Approx(1.0).epsilon(1e-5));  // 0.1 rad in 0.1 s
  CHECK(glm::length(physics::detail::fromBt(motors.motor(3)->targetVelocity())) == Approx(0.5).epsilon(1e-4));
  motors.setTargets(next, t, false, 0.1);
  CHECK(motors.motor(4)->targetVelocity().x() == 0);
  CHECK(motors.motor(3)->targetVelocity().length() == 0);
}
