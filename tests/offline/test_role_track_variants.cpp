// Constructed variants of a walk: mirrored, reversed, retimed, turning, delayed; their names; and what each
// does to the LMA features (a mirror swaps every left feature with its right one).
#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>

#include <eemc/offline/lma_clip_features.hpp>
#include <eemc/offline/role_track.hpp>
#include <eemc/offline/role_track_variants.hpp>
#include <eemc/offline/sample_motion.hpp>

using namespace eemc;

namespace {

RoleTrack sampleTrack() { return roleTrackOf(makeSampleWalk()).value(); }

double largestDifference(const RoleTrack& a, const RoleTrack& b) {
  REQUIRE(a.frames.size() == b.frames.size());
  double worst = 0.0;
  for (std::size_t f = 0; f < a.frames.size(); ++f)
    for (std::size_t r = 0; r < kRoleCount; ++r) worst = std::max(worst, glm::length(a.frames[f][r] - b.frames[f][r]));
  return worst;
}

}  // namespace

TEST_CASE("Role track variants: mirroring and reversing twice give the walk back", "[variants]") {
  const RoleTrack t = sampleTrack();
  CHECK(largestDifference(mirroredRoleTrack(mirroredRoleTrack(t)), t) == 0.0);
  CHECK(largestDifference(reversedRoleTrack(reversedRoleTrack(t)), t) == 0.0);
  const RoleTrack m = mirroredRoleTrack(t);
  CHECK(m.frames[5][index(Role::kLeftWrist)].x == -t.frames[5][index(Role::kRightWrist)].x);
  CHECK(m.frames[5][index(Role::kPelvis)].y == t.frames[5][index(Role::kPelvis)].y);
  const RoleTrack r = reversedRoleTrack(t);
  CHECK(r.frames.front()[index(Role::kNeck)] == t.frames.back()[index(Role::kNeck)]);
}

TEST_CASE("Role track variants: a mirrored walk's features are the walk's with left and right swapped", "[variants]") {
  const RoleTrack t = sampleTrack();
  const auto original = extractClipFeatures(t).value();
  const auto mirrored = extractClipFeatures(mirroredRoleTrack(t)).value();
  REQUIRE(original.size() == mirrored.size());
  const std::pair<LmaFeature, LmaFeature> sides[] = {{LmaFeature::kLeftHandHipDistance, LmaFeature::kRightHandHipDistance},
                                                     {LmaFeature::kLeftHandChestDistance, LmaFeature::kRightHandChestDistance},
                                                     {LmaFeature::kLeftElbowHipDistance, LmaFeature::kRightElbowHipDistance},
                                                     {LmaFeature::kLeftHandSpeed, LmaFeature::kRightHandSpeed},
                                                     {LmaFeature::kLeftFootSpeed, LmaFeature::kRightFootSpeed},
                                                     {LmaFeature::kLeftHandAcceleration, LmaFeature::kRightHandAcceleration},
                                                     {LmaFeature::kLeftFootAcceleration, LmaFeature::kRightFootAcceleration}};
  for (std::size_t k = 0; k < original.size(); ++k) {
    LmaFeatureVector swapped = original[k].features;
    for (auto [l, r] : sides) std::swap(swapped[static_cast<std::size_t>(featureIndex(l))], swapped[static_cast<std::size_t>(featureIndex(r))]);
    for (std::size_t i = 0; i < kLmaFeatureCount; ++i) {
      INFO("keyframe " << k << ", " << kLmaFeatureNames[i]);
      CHECK(mirrored[k].features[i] == Approx(swapped[i]).epsilon(1e-5).margin(1e-6));
    }
  }
}

TEST_CASE("Role track variants: retiming resamples the walk", "[variants]") {
  const RoleTrack t = sampleTrack();
  CHECK(largestDifference(retimedRoleTrack(t, 1.0).value(), t) == 0.0);
  const RoleTrack fast = retimedRoleTrack(t, 2.0).value();
  REQUIRE(fast.frames.size() == (t.frames.size() - 1) / 2 + 1);
  for (std::size_t f = 0; f < fast.frames.size(); ++f) CHECK(fast.frames[f][index(Role::kLeftAnkle)] == t.frames[2 * f][index(Role::kLeftAnkle)]);
  const RoleTrack slow = retimedRoleTrack(t, 0.5).value();
  REQUIRE(slow.frames.size() == 2 * (t.frames.size() - 1) + 1);
  const Vec3 half = 0.5 * (t.frames[3][index(Role::kNeck)] + t.frames[4][index(Role::kNeck)]);
  CHECK(glm::length(slow.frames[7][index(Role::kNeck)] - half) < 1e-12);
  // A faster walk has faster hands: the speed features scale with the rate.
  const auto base = extractClipFeatures(t).value(), quick = extractClipFeatures(retimedRoleTrack(t, 1.15).value()).value();
  double speedBase = 0.0, speedQuick = 0.0;
  const auto s = static_cast<std::size_t>(featureIndex(LmaFeature::kLeftHandSpeed));
  for (const auto& k : base) speedBase += k.features[s] / static_cast<double>(base.size());
  for (const auto& k : quick) speedQuick += k.features[s] / static_cast<double>(quick.size());
  CHECK(speedQuick / speedBase == Approx(1.15).epsilon(0.03));
}

TEST_CASE("Role track variants: a turning walk keeps every pose's shape", "[variants]") {
  const RoleTrack t = sampleTrack();
  const RoleTrack turned = turnedRoleTrack(t, 0.6);
  REQUIRE(turned.frames.size() == t.frames.size());
  for (std::size_t f = 0; f < t.frames.size(); f += 7) {
    for (std::size_t r = 0; r < kRoleCount; ++r) {
      const double before = glm::length(t.frames[f][r] - t.frames[f][index(Role::kPelvis)]);
      const double after = glm::length(turned.frames[f][r] - turned.frames[f][index(Role::kPelvis)]);
      CHECK(after == Approx(before).margin(1e-12));
    }
  }
  // After 5 s at 0.6 rad/s the body faces 3 rad away from where it started.
  const std::size_t f = static_cast<std::size_t>(5.0 / t.frameTime);
  auto facing = [](const PerRole<Vec3>& roles) {
    const Vec3 side = roles[index(Role::kRightHip)] - roles[index(Role::kLeftHip)];
    return std::atan2(side.z, side.x);
  };
  double turn = facing(t.frames[f]) - facing(turned.frames[f]);
  turn = std::remainder(turn, 2.0 * kPi);
  CHECK(std::abs(turn) == Approx(std::remainder(0.6 * 5.0, 2.0 * kPi)).margin(1e-6));
}

TEST_CASE("Role track variants: a delayed walk is the walk from a later frame", "[variants]") {
  const RoleTrack t = sampleTrack();
  const RoleTrack d = delayedRoleTrack(t, 2).value();
  REQUIRE(d.frames.size() == t.frames.size() - 2);
  for (std::size_t f = 0; f < d.frames.size(); ++f)
    for (std::size_t r = 0; r < kRoleCount; ++r) CHECK(d.frames[f][r] == t.frames[f + 2][r]);
  CHECK(d.frameTime == t.frameTime);
  CHECK(delayedRoleTrack(t, 0).value().frames.size() == t.frames.size());
  CHECK(delayedRoleTrack(t, 1000).value().frames.empty());  // more than the walk: nothing left
}

TEST_CASE("Role track variants: names, and the errors for bad ones", "[variants][errors]") {
  const RoleTrack t = sampleTrack();
  CHECK(largestDifference(roleTrackVariant(t, "original").value(), t) == 0.0);
  CHECK(largestDifference(roleTrackVariant(t, "mirrored").value(), mirroredRoleTrack(t)) == 0.0);
  CHECK(largestDifference(roleTrackVariant(t, "reversed").value(), reversedRoleTrack(t)) == 0.0);
  CHECK(roleTrackVariant(t, "tempo:0.85").value().frames.size() == retimedRoleTrack(t, 0.85).value().frames.size());
  CHECK(largestDifference(roleTrackVariant(t, "turning:-0.3").value(), turnedRoleTrack(t, -0.3)) == 0.0);
  CHECK(largestDifference(roleTrackVariant(t, "delayed:3").value(), delayedRoleTrack(t, 3).value()) == 0.0);
  CHECK_THAT(roleTrackVariant(t, "upside-down").error().message, Catch::Contains("unknown variant 'upside-down'"));
  CHECK_THAT(roleTrackVariant(t, "tempo:").error().message, Catch::Contains("unknown variant"));
  CHECK_THAT(roleTrackVariant(t, "tempo:fast").error().message, Catch::Contains("unknown variant"));
  CHECK_THAT(roleTrackVariant(t, "tempo:0").error().message, Catch::Contains("rate must be within [0.25, 4]"));
  CHECK_THAT(roleTrackVariant(t, "tempo:nan").error().message, Catch::Contains("unknown variant"));
  CHECK_THAT(roleTrackVariant(t, "turning:9").error().message, Catch::Contains("within 3 rad/s"));
  CHECK_THAT(roleTrackVariant(t, "delayed:-1").error().message, Catch::Contains("whole number within [0, 1000]"));
  CHECK_THAT(roleTrackVariant(t, "delayed:1.5").error().message, Catch::Contains("whole number within [0, 1000]"));
  RoleTrack one;
  one.frameTime = t.frameTime;
  one.bodyScale = t.bodyScale;
  one.frames = {t.frames[0]};
  CHECK(retimedRoleTrack(one, 1.5).value().frames.size() == 1);
}
