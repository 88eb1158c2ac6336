// The physics settings' ranges: the defaults pass, each setting out of range is refused with an
// error naming it, and the humanoid refuses them before it builds anything.
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/offline/sample_motion.hpp>
#include <eemc/physics/physics_humanoid.hpp>
#include <eemc/physics/physics_settings.hpp>

using namespace eemc;
using namespace eemc::physics;

TEST_CASE("Physics settings: the defaults are in range", "[physics]") {
  const PhysicsSettings s;
  CHECK(validatePhysicsSettings(s).ok());
  CHECK(s.controlHz == 30.0);
  CHECK(s.substeps == 20);
}

TEST_CASE("Physics settings: each setting out of range is refused, naming what must hold", "[physics][errors]") {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  struct Bad {
    const char* what;
    std::function<void(PhysicsSettings&)> set;
    const char* named;
  };
  const Bad cases[] = {
      {"controlHz 0", [](PhysicsSettings& s) { s.controlHz = 0; }, "controlHz > 0"},
      {"substeps 0", [](PhysicsSettings& s) { s.substeps = 0; }, "substeps >= 1"},
      {"solverIterations 0", [](PhysicsSettings& s) { s.solverIterations = 0; }, "settings out of range"},
      {"friction < 0", [](PhysicsSettings& s) { s.groundFriction = -0.1; }, "friction >= 0"},
      {"gainScale 0", [](PhysicsSettings& s) { s.gainScale = 0; }, "gainScale > 0"},
      {"totalMass NaN", [nan](PhysicsSettings& s) { s.totalMass = nan; }, "settings out of range"},
      {"rootFollowsFeetRate inf", [inf](PhysicsSettings& s) { s.rootFollowsFeetRate = inf; }, "rootFollowsFeetRate"},
      {"legSupportOmega < 0", [](PhysicsSettings& s) { s.legSupportOmega = -1; }, "legSupportOmega"},
      {"legSupportZeta NaN", [nan](PhysicsSettings& s) { s.legSupportZeta = nan; }, "legSupportZeta"},
      {"stanceHipPelvisWeight 1.5", [](PhysicsSettings& s) { s.stanceHipPelvisWeight = 1.5; }, "stanceHipPelvisWeight"},
      {"swingThighWorldWeight < 0", [](PhysicsSettings& s) { s.swingThighWorldWeight = -0.5; }, "swingThighWorldWeight"},
      {"stanceHipGainScale 0", [](PhysicsSettings& s) { s.stanceHipGainScale = 0; }, "stanceHipGainScale"},
      {"footPlacementPosition < 0", [](PhysicsSettings& s) { s.footPlacementPosition = -0.3; }, "footPlacementPosition"},
      {"footPlacementVelocity inf", [inf](PhysicsSettings& s) { s.footPlacementVelocity = inf; }, "footPlacementVelocity"},
  };
  for (const Bad& b : cases) {
    INFO(b.what);
    PhysicsSettings s;
    b.set(s);
    const Status st = validatePhysicsSettings(s);
    REQUIRE_FALSE(st.ok());
    CHECK(st.error().code == ErrorCode::kInvalidArgument);
    CHECK_THAT(st.error().message, Catch::StartsWith("physics: ") && Catch::Contains(b.named));
  }
  // The edges of the ranges are in them.
  PhysicsSettings edge;
  edge.groundFriction = 0;
  edge.rootFollowsFeetRate = 0;
  edge.stanceHipPelvisWeight = 0;
  edge.swingThighWorldWeight = 1;
  edge.footPlacementPosition = edge.footPlacementVelocity = 0;
  CHECK(validatePhysicsSettings(edge).ok());
}

TEST_CASE("Physics settings: the humanoid refuses settings out of range with the same error", "[physics][errors]") {
  const BvhClip clip = makeSampleWalk();
  const std::vector<Pose> poses = clip.poses();
  PhysicsSettings s;
  s.stanceHipGainScale = -1;
  auto h = PhysicsHumanoid<Skeleton>::create(clip.skeleton, poses, s);
  REQUIRE_FALSE(h.ok());
  CHECK(h.error().message == validatePhysicsSettings(s).error().message);
  CHECK(PhysicsHumanoid<Skeleton>::create(clip.skeleton, poses).ok());
}
