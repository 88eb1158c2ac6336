// The bundled procedural walk: its length, rate, speed, gait period and named roles, as asked for.
#include <cmath>

#include <catch2/catch.hpp>

#include <eemc/offline/role_track.hpp>
#include <eemc/offline/sample_motion.hpp>

using namespace eemc;

TEST_CASE("Sample walk: the length, frame rate and speed asked for, on a Bandai-named skeleton", "[sample]") {
  SampleWalkOptions o;
  o.seconds = 4.0;
  o.frameRate = 60.0;
  o.speed = 1.0;
  const BvhClip clip = makeSampleWalk(o);
  CHECK(clip.frameCount == 241);
  CHECK(clip.frameTime == Approx(1.0 / 60.0));
  CHECK(clip.skeleton.roleConvention() == "bandai-namco");
  const RoleTrack track = roleTrackOf(clip).value();
  const Vec3 start = track.frames.front()[index(Role::kPelvis)], end = track.frames.back()[index(Role::kPelvis)];
  CHECK((end.z - start.z) / clip.duration() == Approx(1.0).epsilon(0.02));  // walking along +Z
  CHECK(std::abs(end.x - start.x) < 0.05);
}

TEST_CASE("Sample walk: the gait repeats every step period", "[sample]") {
  SampleWalkOptions o;
  o.frameRate = 50.0;
  o.stepPeriod = 1.0;  // 50 frames per cycle
  const BvhClip clip = makeSampleWalk(o);
  const RoleTrack track = roleTrackOf(clip).value();
  for (int f = 10; f + 50 < clip.frameCount; f += 37) {
    const auto& a = track.frames[static_cast<std::size_t>(f)];
    const auto& b = track.frames[static_cast<std::size_t>(f + 50)];
    const Vec3 travel = b[index(Role::kPelvis)] - a[index(Role::kPelvis)];
    INFO("frame " << f);
    for (std::size_t r = 0; r < kRoleCount; ++r) CHECK(glm::length(b[r] - a[r] - travel) < 1e-6);  // the same pose, moved on
    CHECK(travel.z == Approx(o.speed * o.stepPeriod).epsilon(1e-6));
  }
}
