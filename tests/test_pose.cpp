// Poses: validation of what a frame hands the library.
#include <cmath>

#include <catch2/catch.hpp>

#include <eemc/pose.hpp>
#include <eemc/sample_motion.hpp>

using namespace eemc;

TEST_CASE("Pose: validation names non-finite joints and size mismatches", "[skeleton][errors]") {
  const BvhClip clip = makeSampleWalk();
  Pose p = clip.pose(0);
  CHECK(validatePose(clip.skeleton, p.translations, p.rotations).ok());
  p.rotations[3].x = std::nan("");
  CHECK_THAT(validatePose(clip.skeleton, p.translations, p.rotations).error().message, Catch::Contains("joint 3 rotation"));
  p.rotations[3] = Quat(0, 0, 0, 0);
  CHECK_THAT(validatePose(clip.skeleton, p.translations, p.rotations).error().message, Catch::Contains("joint 3 rotation is not a unit quaternion (norm 0"));
  p.rotations[3] = Quat(1, 0, 0, 0);
  p.translations[2].y = -2e7;
  CHECK_THAT(validatePose(clip.skeleton, p.translations, p.rotations).error().message, Catch::Contains("joint 2 translation is beyond 1e7"));
  p.rotations.pop_back();
  CHECK_THAT(validatePose(clip.skeleton, p.translations, p.rotations).error().message, Catch::Contains("skeleton has 21 joints"));
}
