// The physics character on an engine rig: the same clip on a rig with turned bind frames, another up
// axis, other units and either handedness builds the same body and walks the same way as on the BVH
// skeleton, and the rig's own poses go in and come out.
#include <tuple>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/physics/physics_simulation.hpp>

#include "support/shared_data.hpp"
#include "support/shipped_models.hpp"
#include "support/test_rigs.hpp"

using namespace eemc;
using namespace eemc::physics;
using eemc::test::readSharedClip;

namespace {

std::vector<Pose> onRig(const test::RigConversion& c, const std::vector<Pose>& poses) {
  std::vector<Pose> out;
  for (const Pose& p : poses) out.push_back(test::toRig(c, p));
  return out;
}

// Canonical role-joint positions of a pose of the original skeleton.
RoleFrames framesOf(const PhysicsHumanoid<Skeleton>& h, const Pose& pose) {
  RoleFrames fr;
  h.roleFrames(pose, fr);
  return fr;
}

const std::tuple<Axis, double, Handedness> kRigs[] = {
    {Axis::kZ, 0.0254, Handedness::kRight}, {Axis::kY, 0.01, Handedness::kLeft}, {Axis::kZ, 0.01, Handedness::kLeft}};

}  // namespace

TEST_CASE("Physics on an engine rig: the same body as on the BVH skeleton, poses in the rig's own terms", "[physics][shared-data]") {
  const BvhClip clip = readSharedClip();
  const std::vector<Pose> poses = clip.poses();
  auto original = PhysicsHumanoid<Skeleton>::create(clip.skeleton, poses);
  REQUIRE(original.ok());
  const PhysicsHumanoid<Skeleton>& A = **original;
  for (const auto& [up, unit, hand] : kRigs) {
    INFO("up " << int(up) << ", " << unit << " m per unit, " << (hand == Handedness::kLeft ? "left" : "right") << "-handed");
    const test::RigConversion c = test::convertRig(clip.skeleton, up, unit, 11, hand);
    const std::vector<Pose> native = onRig(c, poses);
    auto rig = PhysicsHumanoid<test::TestRig>::create(c.rig, native);
    REQUIRE(rig.ok());
    PhysicsHumanoid<test::TestRig>& B = **rig;
    CHECK(B.totalMass() == Approx(A.totalMass()).epsilon(1e-9));
    CHECK(B.bodyScale() == Approx(A.bodyScale()).epsilon(1e-9));
    CHECK(B.groundHeight() == Approx(A.groundHeight()).margin(1e-9));
    CHECK(B.standingPelvisHeight() == Approx(A.standingPelvisHeight()).epsilon(1e-9));
    const RoleFrames fa = framesOf(A, poses[40]);
    RoleFrames fb;
    B.roleFrames(native[40], fb);
    for (std::size_t l = 0; l < kLinkCount; ++l) {
      INFO("link " << l);
      CHECK(B.link(l).mass == Approx(A.link(l).mass).epsilon(1e-9));
      CHECK(B.link(l).radius == Approx(A.link(l).radius).margin(1e-9));
      CHECK(B.link(l).halfLength == Approx(A.link(l).halfLength).margin(1e-9));
      CHECK(glm::length(B.link(l).halfExtents - A.link(l).halfExtents) < 1e-9);
      CHECK(B.link(l).hingeLo == Approx(A.link(l).hingeLo).margin(1e-7));
      CHECK(B.link(l).hingeHi == Approx(A.link(l).hingeHi).margin(1e-7));
      // The same link in the world: the Bullet frame (joint frame x C) agrees, whatever the bind frames.
      CHECK(glm::length(fa.pos[l] - fb.pos[l]) < 1e-9);
      const Quat bodyA = fa.rot[l] * A.link(l).jointToBody, bodyB = fb.rot[l] * B.link(l).jointToBody;
      // Capsules may turn about their own axis (their inertia is symmetric about it); the axis agrees.
      CHECK(glm::length(bodyA * Vec3(0, 1, 0) - bodyB * Vec3(0, 1, 0)) < 1e-9);
    }
    // The pose the body shows comes back as the rig's pose: the same role positions as the original's.
    B.resetToPose(native[70], native[71], clip.frameTime);
    Pose shown(c.rig.jointCount());
    B.simulatedPose(native[70], shown);
    RoleFrames back;
    B.roleFrames(shown, back);
    const RoleFrames want = framesOf(A, poses[70]);
    CHECK(glm::length(back.pos[0] - want.pos[0]) < 1e-6);
    for (std::size_t l = 1; l < kLinkCount; ++l) CHECK(glm::length(back.pos[l] - want.pos[l]) < 0.02);
  }
}

TEST_CASE("Physics on an engine rig: the simulated walk and its edit match the BVH skeleton's", "[physics][shared-data]") {
  const BvhClip clip = readSharedClip();
  const std::vector<Pose> poses = clip.poses();
  const auto models = test::shippedModels();
  PhysicsRunSettings rs;
  rs.seconds = 3.0;
  const Pad sad = kEmotionPresets[0].pad;  // Sad
  auto run = [&](auto& sim) {
    REQUIRE(sim.prepareEdit(sad).ok());
    for (int i = 0; i < 60; ++i) REQUIRE(sim.step().ok());
  };
  auto a = PhysicsSimulation<Skeleton>::create(clip.skeleton, poses, clip.frameTime, models, rs);
  REQUIRE(a.ok());
  run(**a);
  const PhysicsHumanoid<Skeleton>& A = (*a)->humanoid();
  for (const auto& [up, unit, hand] : kRigs) {
    INFO("up " << int(up) << ", " << unit << " m per unit, " << (hand == Handedness::kLeft ? "left" : "right") << "-handed");
    const test::RigConversion c = test::convertRig(clip.skeleton, up, unit, 11, hand);
    auto b = PhysicsSimulation<test::TestRig>::create(c.rig, onRig(c, poses), clip.frameTime, models, rs);
    REQUIRE(b.ok());
    run(**b);
    CHECK_FALSE((*b)->stats().fell);
    // Two seconds of an edited walk: the bodies agree to a centimetre or two (the rigs differ by rounding
    // only, which the contacts amplify: with the shipped models 14 mm for both Z-up rigs and a residual
    // 2.3 % apart, where the models before the turning walks gave 2.6 mm and 0.01 mm).
    double worst = 0;
    for (std::size_t f = 0; f < (*a)->simulatedPoses().size(); ++f) {
      const RoleFrames fa = framesOf(A, (*a)->simulatedPoses()[f]);
      RoleFrames fb;
      (*b)->humanoid().roleFrames((*b)->simulatedPoses()[f], fb);
      for (std::size_t l = 0; l < kLinkCount; ++l) worst = std::max(worst, glm::length(fa.pos[l] - fb.pos[l]));
      // The rig's own poses come back: converted to the original skeleton they are its simulated poses.
      if (f == 30) {
        const RoleFrames viaOriginal = framesOf(A, test::fromRig(c, (*b)->simulatedPoses()[f]));
        for (std::size_t l = 0; l < kLinkCount; ++l) CHECK(glm::length(viaOriginal.pos[l] - fb.pos[l]) < 1e-6);
      }
    }
    INFO("largest role-joint gap " << worst << " m");
    CHECK(worst < 0.02);
    CHECK((*b)->stats().residualForceMean == Approx((*a)->stats().residualForceMean).epsilon(0.03));
  }
}

TEST_CASE("Physics on an engine rig: a rig with a role left unmapped is refused, naming the role", "[physics][errors][shared-data]") {
  const BvhClip clip = readSharedClip();
  test::RigConversion c = test::convertRig(clip.skeleton, Axis::kZ, 0.01, 3);
  c.rig.roles[index(Role::kLeftKnee)] = -1;
  const std::vector<Pose> native = onRig(c, clip.poses());
  auto h = PhysicsHumanoid<test::TestRig>::create(c.rig, native);
  REQUIRE_FALSE(h.ok());
  CHECK_THAT(h.error().message, Catch::Contains("physics") && Catch::Contains(std::string(roleName(Role::kLeftKnee))));
  auto sim = PhysicsSimulation<test::TestRig>::create(c.rig, native, clip.frameTime, test::shippedModels());
  REQUIRE_FALSE(sim.ok());
  // Two frames at least, and a frame time.
  c.rig.roles[index(Role::kLeftKnee)] = clip.skeleton.roleJoint(Role::kLeftKnee);
  auto short_ = LoopedReference<test::TestRig>::create(c.rig, std::vector<Pose>(native.begin(), native.begin() + 1), clip.frameTime);
  REQUIRE_FALSE(short_.ok());
  CHECK_THAT(short_.error().message, Catch::Contains("at least 2 frames"));
  auto still = LoopedReference<test::TestRig>::create(c.rig, native, 0.0);
  REQUIRE_FALSE(still.ok());
}
