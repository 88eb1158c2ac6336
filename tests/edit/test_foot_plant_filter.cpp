// The foot-plant filter: a planted foot keeps its place while the rules move a swinging one.
#include <cmath>
#include <memory>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/edit/foot_plant_filter.hpp>
#include <eemc/emotion_controller.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/offline/motion_quality.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/shared_data.hpp"
#include "support/shipped_models.hpp"

using namespace eemc;
using test::shippedModels;

TEST_CASE("Foot plant filter: a planted foot keeps its offset, a swinging foot follows the rule", "[effort][plant]") {
  FootPlantFilter f;
  const double dt = 1.0 / 30.0;
  Vec3 ankle(0.0, 0.1, 0.0);
  const Vec3 first = f.filter(0, ankle, Vec3(0.05, 0, 0), 0.0, 1.0);
  CHECK(first == Vec3(0.05, 0, 0));
  // Standing still while the rule's offset turns: the applied offset does not move.
  for (int i = 1; i <= 15; ++i) {
    const double a = 0.1 * i;
    const Vec3 out = f.filter(0, ankle, Vec3(0.05 * std::cos(a), 0, 0.05 * std::sin(a)), dt, 1.0);
    CHECK(f.planted(0));
    CHECK(glm::length(out - first) == 0.0);
  }
  // Swinging at 2 m/s, lifted 8 cm off the ground: the offset converges to the rule's.
  const Vec3 rule(-0.03, 0.0, 0.02);
  ankle.y += 0.08;
  Vec3 out;
  for (int i = 0; i < 12; ++i) {
    ankle.z += 2.0 * dt;
    out = f.filter(0, ankle, rule, dt, 1.0);
    CHECK_FALSE(f.planted(0));
  }
  CHECK(glm::length(out - rule) < 1e-3);
  // Hysteresis: 0.85 m/s is between the thresholds, so a swinging foot stays swinging...
  ankle.z += 0.85 * dt;
  f.filter(0, ankle, rule, dt, 1.0);
  CHECK_FALSE(f.planted(0));
  // ...and a planted one stays planted; the thresholds scale with the body (s = 2 doubles them).
  for (int i = 0; i < 3; ++i) f.filter(0, ankle, rule, dt, 1.0);
  CHECK(f.planted(0));
  ankle.z += 1.5 * dt;
  const Vec3 before = f.filter(0, ankle, rule, dt, 2.0);
  CHECK(f.planted(0));
  // Back on the ground (within 1.5 cm of its lowest) a foot landing at 1.2 m/s counts as planted (the
  // capture's ankle still slides at heel strike); one skimming the ground at 2.5 m/s does not.
  ankle.y -= 0.075;
  ankle.z += 1.2 * dt;
  const Vec3 held = f.filter(0, ankle, Vec3(0.1, 0.0, 0.0), dt, 1.0);
  CHECK(f.planted(0));
  CHECK(held == before);
  ankle.z += 2.5 * dt;
  f.filter(0, ankle, Vec3(0.1, 0.0, 0.0), dt, 1.0);
  CHECK_FALSE(f.planted(0));
  // The other foot is independent, and reset() forgets both.
  CHECK_FALSE(f.planted(1));
  f.reset();
  CHECK_FALSE(f.planted(0));
}

TEST_CASE("Foot plant: a planted foot follows the fade when the edit is cleared, no jump at the end", "[effort][plant][controller]") {
  const BvhClip clip = readBvhFile(test::sharedClip("dataset-1_walk_normal_001.bvh")).value();
  const Skeleton& s = clip.skeleton;
  // The rules at full strength: the feet rule must move the feet for the fade to be seen.
  ControllerSettings rulesOnly;
  rulesOnly.expression.enabled = false;
  auto ctl = EmotionController<Skeleton>::create(s, shippedModels(), rulesOnly).value();
  Pose in(s.jointCount()), out(s.jointCount());
  std::vector<Vec3> wp(s.jointCount()), wb(s.jointCount());
  std::vector<Quat> wr(s.jointCount());
  PerRole<Vec3> edited{}, base{};
  // Offset of each ankle from the baseline on one frame.
  auto ankleOffsets = [&](std::array<Vec3, 2>& o) {
    forwardKinematics(s, out, wp, wr);
    forwardKinematics(s, in, wb, wr);
    canonicalRolePositions(s, wp, edited);
    canonicalRolePositions(s, wb, base);
    o[0] = edited[index(Role::kLeftAnkle)] - base[index(Role::kLeftAnkle)];
    o[1] = edited[index(Role::kRightAnkle)] - base[index(Role::kRightAnkle)];
  };
  int f = 0;
  auto frame = [&] {
    clip.poseInto(f++ % clip.frameCount, in);
    REQUIRE(ctl.update(in, clip.frameTime, out).ok());
  };
  for (int i = 0; i < 60; ++i) frame();
  REQUIRE(ctl.setTargetPAD(findEmotionPreset("Sad")->pad).ok());
  for (int i = 0; i < 60; ++i) frame();
  REQUIRE(ctl.synthesisStatus() == SynthesisStatus::kReady);
  INFO("c5 = " << ctl.coefficients()[5]);
  REQUIRE(std::abs(ctl.coefficients()[5] - 1.0) > 0.2);  // the stance rule moves the feet noticeably
  ctl.clearTarget();
  std::array<Vec3, 2> previous{}, now{};
  ankleOffsets(previous);
  std::array<Vec3, 2> lastAnkle = {base[index(Role::kLeftAnkle)], base[index(Role::kRightAnkle)]};
  double largestOffset = 0.0, largestStep = 0.0;
  for (int i = 0; i < 30; ++i) {  // the 0.5 s fade and beyond
    frame();
    ankleOffsets(now);
    for (int side = 0; side < 2; ++side) {
      largestOffset = std::max(largestOffset, glm::length(previous[side]));
      // Planted in the baseline (slow horizontally): a jump of the offset here is a sliding foot.
      const Vec3 ankle = base[index(side == 0 ? Role::kLeftAnkle : Role::kRightAnkle)];
      const bool planted = std::hypot(ankle.x - lastAnkle[side].x, ankle.z - lastAnkle[side].z) / clip.frameTime < 0.5;
      if (planted) largestStep = std::max(largestStep, glm::length(now[side] - previous[side]));
      lastAnkle[side] = ankle;
    }
    previous = now;
  }
  INFO("largest ankle offset " << largestOffset << " m, largest change of a planted foot in one frame " << largestStep << " m");
  CHECK(largestOffset > 0.02);
  CHECK(largestStep < 0.3 * largestOffset);
  CHECK(glm::length(now[0]) < 1e-9);  // back on the baseline
  CHECK(glm::length(now[1]) < 1e-9);
}
