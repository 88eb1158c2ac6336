// The physics humanoid: the original's masses and gains scaled to the character, the pose <-> link
// round trip, and skeletons it cannot be built from.
#include <string>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/offline/sample_motion.hpp>
#include <eemc/physics/physics_humanoid.hpp>
#include <eemc/physics/physics_simulation.hpp>

#include "support/shared_data.hpp"
#include "support/shipped_models.hpp"

using namespace eemc;
using namespace eemc::physics;
using eemc::test::readSharedClip;

TEST_CASE("Physics humanoid: the original's masses and gains scaled to the character, hinges and feet fitted", "[physics]") {
  const BvhClip clip = readSharedClip();
  auto ref = LoopedReference<Skeleton>::create(clip);
  REQUIRE(ref.ok());
  auto h = PhysicsHumanoid<Skeleton>::create(clip.skeleton, ref->clipPoses());
  REQUIRE(h.ok());
  const PhysicsHumanoid<Skeleton>& H = **h;
  const double s = H.bodyScale() / eemc::kReferenceBodyScale;
  CHECK(H.totalMass() == Approx(45.0 * s * s * s));
  double sum = 0;
  for (std::size_t l = 0; l < kLinkCount; ++l) sum += H.link(l).mass;
  CHECK(sum == Approx(H.totalMass()));
  const double g = (H.totalMass() / 45.0) * s * s;
  CHECK(H.link(1).kp == Approx(1000 * g));        // chest
  CHECK(H.link(4).kd == Approx(50 * g));          // knee
  CHECK(H.link(10).maxTorque == Approx(60 * g));  // elbow
  CHECK(H.link(11).kind == JointKind::kFixed);
  for (std::size_t l : {4u, 7u, 10u, 13u}) {
    CHECK(H.link(l).kind == JointKind::kRevolute);
    CHECK(glm::length(H.link(l).hingeAxis) == Approx(1.0));
    CHECK(H.link(l).hingeLo <= 0.0);
    CHECK(H.link(l).hingeHi >= degToRad(150.0));
  }
  CHECK(H.groundHeight() == 0.0);
  CHECK(H.standingPelvisHeight() > 0.7);
  CHECK(H.standingPelvisHeight() < 1.1);
}

TEST_CASE("Physics humanoid: a pose survives pose -> bodies -> pose", "[physics]") {
  const BvhClip clip = readSharedClip();
  auto ref = LoopedReference<Skeleton>::create(clip);
  auto h = PhysicsHumanoid<Skeleton>::create(clip.skeleton, ref->clipPoses());
  REQUIRE(h.ok());
  PhysicsHumanoid<Skeleton>& H = **h;
  const Pose& p0 = ref->clipPoses()[70];
  H.resetToPose(p0, ref->clipPoses()[71], clip.frameTime);
  RoleFrames a, b;
  H.roleFrames(p0, a);
  H.simulatedFrames(b);
  for (std::size_t l = 0; l < kLinkCount; ++l) {
    INFO("link " << l);
    // Spines and clavicles are folded into rigid links and hinges keep only their flexion: a few cm / degrees.
    CHECK(glm::length(a.pos[l] - b.pos[l]) < 0.02);
    if (H.link(l).kind != JointKind::kFixed) CHECK(physics::detail::rotationAngle(a.rot[l], b.rot[l]) < degToRad(5.0));
  }
  CHECK(glm::length(a.pos[0] - b.pos[0]) < 1e-5);
}

TEST_CASE("Physics: a skeleton the humanoid cannot be built from is an error, not a crash", "[physics][errors]") {
  // The bundled walk with every OFFSET shrunk 1000-fold: roles map, but the legs are millimetres long.
  std::string text = writeBvhString(makeSampleWalk());
  std::string shrunk;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const auto at = line.find("OFFSET");
    if (at != std::string::npos) {
      std::istringstream nums(line.substr(at + 6));
      double x = 0, y = 0, z = 0;
      nums >> x >> y >> z;
      line = line.substr(0, at) + "OFFSET " + std::to_string(x / 1000) + " " + std::to_string(y / 1000) + " " + std::to_string(z / 1000);
    }
    shrunk += line + "\n";
  }
  BvhReadOptions centimetres;
  centimetres.metresPerFileUnit = 0.01;  // no unit detection: the skeleton stays tiny
  auto clip = readBvhString(shrunk, "tiny.bvh", centimetres);
  REQUIRE(clip.ok());
  auto sim = PhysicsSimulation<Skeleton>::create(*clip, test::shippedModels());
  REQUIRE_FALSE(sim.ok());
  CHECK_THAT(sim.error().message, Catch::Contains("implausible body scale"));
}
