// Role tracks: a clip as the analysis sees it, and the body scale L it is measured in.
#include <array>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/offline/role_track.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/shared_data.hpp"

using namespace eemc;

TEST_CASE("Body scale: a zero and an overflowing leg are told apart", "[skeleton][errors]") {
  const BvhClip clip = makeSampleWalk();
  std::vector<JointDesc> joints;
  for (int j = 0; j < clip.skeleton.jointCount(); ++j) joints.push_back(clip.skeleton.joint(j));
  double L = 0.0;
  REQUIRE(checkBodyScale(clip.skeleton, L).ok());
  auto withLegBones = [&](double length) {  // thighs and shins
    std::vector<JointDesc> changed = joints;
    for (auto& j : changed)
      if (j.name == "LowerLeg_L" || j.name == "LowerLeg_R" || j.name == "Foot_L" || j.name == "Foot_R") j.restOffset = Vec3(0.0, -length, 0.0);
    return Skeleton::create(changed).value();
  };
  CHECK_THAT(checkBodyScale(withLegBones(0.0), L).error().message, Catch::Contains("is zero"));
  CHECK_THAT(checkBodyScale(withLegBones(1e308), L).error().message, Catch::Contains("is not finite"));
}

TEST_CASE("Role track: one entry per frame, canonical (Y up, metres), at the clip's frame time", "[skeleton]") {
  const BvhClip clip = makeSampleWalk();
  const RoleTrack track = roleTrackOf(clip).value();
  CHECK(track.frames.size() == static_cast<std::size_t>(clip.frameCount));
  CHECK(track.frameTime == clip.frameTime);
  double L = 0.0;
  REQUIRE(checkBodyScale(clip.skeleton, L).ok());
  CHECK(track.bodyScale == L);
  for (const auto& roles : track.frames) {
    CHECK(roles[index(Role::kNeck)].y > roles[index(Role::kPelvis)].y);
    CHECK(roles[index(Role::kPelvis)].y > roles[index(Role::kLeftAnkle)].y);
  }
}

TEST_CASE("Role track: the rest spine of the rigs the models learned from is the reference", "[skeleton][shared]") {
  // Every skeleton of both datasets reads its spine as it is: their features are what training saw.
  for (const char* name :
       {"dataset-1_walk_normal_001.bvh", "dataset-1_dash_normal_001.bvh", "dataset-2_walk_normal_001.bvh", "dataset-2_run_feminine_001.bvh"}) {
    INFO(name);
    const RoleTrack t = roleTrackOf(test::readSharedClip(name)).value();
    const auto e = LmaFeatureExtractor::create(t.bodyScale, t.restSpine).value();
    CHECK(e.spineFactor() == std::array<double, 2>{1.0, 1.0});
  }
  // The bundled walk's back is 2.5 % shorter for its legs: it is read at the reference's proportions.
  const RoleTrack sample = roleTrackOf(makeSampleWalk()).value();
  CHECK(sample.restSpine.chestPelvis == Approx(0.3012).epsilon(1e-3));
  const auto e = LmaFeatureExtractor::create(sample.bodyScale, sample.restSpine).value();
  CHECK(e.spineFactor()[0] == Approx(kReferenceRestSpine.chestPelvis / sample.restSpine.chestPelvis));
}
