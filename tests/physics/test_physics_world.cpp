// The physics character's Bullet world: one multibody of the body model's links and shapes on a
// ground plane, the solver's settings, a body put into a pose, and a body in the air falling at g.
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/core/math.hpp>
#include <eemc/offline/sample_motion.hpp>
#include <eemc/physics/physics_humanoid.hpp>
#include <eemc/physics/physics_world.hpp>

using namespace eemc;
using namespace eemc::physics;

namespace {

int shapeOf(const PhysicsWorld& w, std::size_t l) {
  const auto* compound = static_cast<const btCompoundShape*>(w.collider(l)->getCollisionShape());
  return compound->getChildShape(0)->getShapeType();
}

}  // namespace

TEST_CASE("Physics world: one multibody with the body model's joints, masses and shapes, on its ground", "[physics]") {
  const BvhClip clip = makeSampleWalk();
  const std::vector<Pose> poses = clip.poses();
  auto h = PhysicsHumanoid<Skeleton>::create(clip.skeleton, poses);
  REQUIRE(h.ok());
  const BodyModel& body = (*h)->bodyModel();
  PhysicsSettings s;
  s.solverIterations = 7;
  s.groundFriction = 0.5;
  PhysicsWorld w(body, s);
  REQUIRE(w.body()->getNumLinks() == static_cast<int>(kLinkCount) - 1);
  CHECK(w.body()->getBaseMass() == Approx(body.links[0].mass));
  for (std::size_t l = 1; l < kLinkCount; ++l) {
    INFO("link " << l);
    const int bl = static_cast<int>(l) - 1;
    CHECK(w.body()->getLinkMass(bl) == Approx(body.links[l].mass));
    CHECK(w.body()->getParent(bl) == kLinkParents[l] - 1);
    const auto type = w.body()->getLink(bl).m_jointType;
    CHECK(type == (kLinkKinds[l] == JointKind::kSpherical  ? btMultibodyLink::eSpherical
                   : kLinkKinds[l] == JointKind::kRevolute ? btMultibodyLink::eRevolute
                                                           : btMultibodyLink::eFixed));
    CHECK(shapeOf(w, l) == (isFootLink(l) ? BOX_SHAPE_PROXYTYPE : CAPSULE_SHAPE_PROXYTYPE));
  }
  CHECK(w.world()->getGravity().y() == Approx(-kGravity));
  CHECK(w.world()->getSolverInfo().m_numIterations == 7);
  CHECK(w.ground()->getFriction() == Approx(0.5));
  CHECK(static_cast<const btStaticPlaneShape*>(w.ground()->getCollisionShape())->getPlaneConstant() == Approx(body.groundY));
  CHECK(w.world()->getNumMultibodies() == 1);
  CHECK(w.world()->getNumMultiBodyConstraints() == 0);  // the servos are JointMotors'
}

TEST_CASE("Physics world: a body put into a pose has its link frames, joints and velocities", "[physics]") {
  const BvhClip clip = makeSampleWalk();
  const std::vector<Pose> poses = clip.poses();
  auto h = PhysicsHumanoid<Skeleton>::create(clip.skeleton, poses);
  REQUIRE(h.ok());
  PhysicsWorld w((*h)->bodyModel(), PhysicsSettings{});
  w.updateTransforms();
  LinkTargets a, b;
  (*h)->targetsFromPose(poses[50], a);
  (*h)->targetsFromPose(poses[51], b);
  w.setState(a, b, clip.frameTime);
  RoleFrames want;
  (*h)->roleFrames(poses[50], want);
  CHECK(glm::length(physics::detail::fromBt(w.pivotOf(0)) - a.rootCom) < 1e-5);
  for (std::size_t l = 1; l < kLinkCount; ++l) {
    INFO("link " << l);
    // Spines and clavicles are folded into rigid links and hinges keep only their flexion: a few cm / degrees.
    CHECK(glm::length(physics::detail::fromBt(w.pivotOf(l)) - want.pos[l]) < 0.02);
    if (kLinkKinds[l] != JointKind::kFixed) CHECK(physics::detail::rotationAngle(w.linkFrame(l), want.rot[l]) < degToRad(5.0));
  }
  const Vec3 v = physics::detail::fromBt(w.body()->getBaseVel()), expected = (b.rootCom - a.rootCom) / clip.frameTime;
  CHECK(glm::length(v - expected) < 1e-4 * glm::length(expected) + 1e-5);
  CHECK(w.body()->getJointVel(3) == Approx((b.hingeAngle[4] - a.hingeAngle[4]) / clip.frameTime).margin(1e-4));  // the left knee
}

TEST_CASE("Physics world: a body in the air falls at g, every link together", "[physics]") {
  const BvhClip clip = makeSampleWalk();
  const std::vector<Pose> poses = clip.poses();
  auto h = PhysicsHumanoid<Skeleton>::create(clip.skeleton, poses);
  REQUIRE(h.ok());
  PhysicsWorld w((*h)->bodyModel(), PhysicsSettings{});
  LinkTargets a;
  (*h)->targetsFromPose(poses[10], a);
  a.rootCom.y += 3.0;  // far from the ground
  w.setState(a, a, 1.0);
  const double dt = 1.0 / 600.0;
  for (int i = 0; i < 60; ++i) w.step(dt);
  LinkState s;
  w.linkStates(s);
  for (std::size_t l = 0; l < kLinkCount; ++l) {
    INFO("link " << l);
    CHECK(s.vel[l].y == Approx(-kGravity * 60 * dt).epsilon(1e-3));
    CHECK(std::abs(s.vel[l].x) + std::abs(s.vel[l].z) < 1e-3);
    CHECK(glm::length(s.omega[l]) < 1e-3);
  }
  // Dropped 0.5 g t^2 (the integrator's steps add 1.7 % at 60 steps).
  CHECK(a.rootCom.y - physics::detail::fromBt(w.pivotOf(0)).y == Approx(0.5 * kGravity * 0.01).epsilon(0.03));
}
