// The CMU-style test rig (tools/common/cmu_style_rig.hpp, `eemc cmu-style`): CMU names and unit, the
// neck on the chest, the rest of the motion unchanged; and the file it writes reads back on its own.
#include <algorithm>
#include <filesystem>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "cmu_style_rig.hpp"
#include "support/shared_data.hpp"

using namespace eemc;

namespace {

int jointNamed(const Skeleton& s, const std::string& name) {
  for (int j = 0; j < s.jointCount(); ++j)
    if (s.jointName(j) == name) return j;
  return -1;
}

std::vector<Vec3> worldAt(const BvhClip& clip, int f) {
  std::vector<Vec3> pos(static_cast<std::size_t>(clip.skeleton.jointCount()));
  std::vector<Quat> rot(pos.size());
  forwardKinematics(clip.skeleton, clip.pose(f), pos, rot);
  return pos;
}

}  // namespace

TEST_CASE("CMU-style rig: CMU names and unit, the neck on the chest, the rest of the body moving as before", "[cli][rigs]") {
  const BvhClip walk = makeSampleWalk();
  auto converted = tools::cmuStyleClip(walk);
  REQUIRE(converted.ok());
  const Skeleton& s = converted->skeleton;
  REQUIRE(s.jointCount() == walk.skeleton.jointCount());
  for (const char* name : {"Spine1", "LeftUpLeg", "RightLeg", "LeftFoot", "LeftArm", "RightForeArm", "LeftHand", "Neck", "Head"})
    CHECK(jointNamed(s, name) >= 0);
  CHECK(jointNamed(s, "Chest") < 0);
  const int neck = jointNamed(s, "Neck"), head = jointNamed(s, "Head"), chest = jointNamed(s, "Spine1");
  CHECK(s.restOffset(neck) == Vec3(0.0));  // the zero-length chest-to-neck bone
  CHECK(converted->metresPerFileUnit == kCmuMetresPerUnit);
  REQUIRE(s.hasRoles());
  // At rest the head is where it was; moving, only the head's chain differs, by the neck's turn of the
  // removed bone (millimetres on this walk).
  std::vector<Vec3> restBefore(static_cast<std::size_t>(s.jointCount())), restAfter(restBefore.size());
  std::vector<Quat> rot(restBefore.size());
  forwardKinematics(walk.skeleton, restPose(walk.skeleton), restBefore, rot);
  forwardKinematics(s, restPose(s), restAfter, rot);
  CHECK(glm::length(restAfter[static_cast<std::size_t>(head)] - restBefore[static_cast<std::size_t>(head)]) < 1e-9);
  double headMoved = 0.0, othersMoved = 0.0;
  for (int f = 0; f < walk.frameCount; f += 7) {
    const auto a = worldAt(walk, f), b = worldAt(*converted, f);
    for (int j = 0; j < s.jointCount(); ++j) {
      const double d = glm::length(a[static_cast<std::size_t>(j)] - b[static_cast<std::size_t>(j)]);
      bool inHeadChain = false;
      for (int k = j; k >= 0; k = s.parent(k)) inHeadChain |= k == neck;
      if (inHeadChain && j != neck)
        headMoved = std::max(headMoved, d);
      else if (j != neck)
        othersMoved = std::max(othersMoved, d);
    }
    CHECK(glm::length(b[static_cast<std::size_t>(neck)] - b[static_cast<std::size_t>(chest)]) < 1e-9);
  }
  CHECK(othersMoved < 1e-9);
  CHECK(headMoved < 0.03);
  // Written and read back with no units given, the reader finds CMU's unit from the leg.
  const std::string path = test::tmpPath("cmu_style_sample.bvh");
  REQUIRE(writeBvhFile(path, *converted).ok());
  auto back = readBvhFile(path);
  REQUIRE(back.ok());
  CHECK(back->metresPerFileUnit == Approx(kCmuMetresPerUnit));
  CHECK_THAT(back->unitsReason, Catch::Contains("CMU"));
}

TEST_CASE("CMU-style rig: a skeleton without a neck under a chest is refused by name", "[cli][rigs][errors]") {
  BvhClip walk = makeSampleWalk();
  std::vector<JointDesc> joints;
  for (int j = 0; j < walk.skeleton.jointCount(); ++j) joints.push_back(walk.skeleton.joint(j));
  for (JointDesc& d : joints)
    if (d.name == "Neck") d.name = "Collar";
  walk.skeleton = Skeleton::create(std::move(joints), walk.skeleton.canonicalFrame()).value();
  auto r = tools::cmuStyleClip(walk);
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.error().message, Catch::Contains("\"Neck\" under \"Chest\""));
}

TEST_CASE("CLI cmu-style: writes the converted clip; bad input exits non-zero", "[cli][rigs]") {
  const std::string in = test::tmpPath("cmu_style_in.bvh"), out = test::tmpPath("cmu_style_out.bvh");
  REQUIRE(writeBvhFile(in, makeSampleWalk()).ok());
  std::filesystem::remove(out);
  const auto r = test::runCommand(std::string(EEMC_CLI_PATH) + " cmu-style " + in + " -o " + out);
  REQUIRE(r.status == 0);
  auto back = readBvhFile(out);
  REQUIRE(back.ok());
  CHECK(jointNamed(back->skeleton, "LeftUpLeg") >= 0);
  CHECK(back->metresPerFileUnit == Approx(kCmuMetresPerUnit));
  CHECK(test::runCommand(std::string(EEMC_CLI_PATH) + " cmu-style -o " + out).status == 2);
  const auto missing = test::runCommand(std::string(EEMC_CLI_PATH) + " cmu-style /nonexistent.bvh -o " + out);
  CHECK(missing.status != 0);
  CHECK_THAT(missing.output, Catch::Contains("/nonexistent.bvh"));
}

TEST_CASE("CMU-style rig: a captured clip's neck translation goes to its head, the neck stays on the chest", "[cli][rigs][shared]") {
  auto walk = readBvhFile(test::sharedClip("dataset-2_walk_normal_002.bvh"));
  REQUIRE(walk.ok());
  auto converted = tools::cmuStyleClip(*walk);
  REQUIRE(converted.ok());
  const Skeleton& s = converted->skeleton;
  const int neck = jointNamed(s, "Neck"), head = jointNamed(s, "Head"), chest = jointNamed(s, "Spine1"), hand = jointNamed(s, "LeftHand");
  double headMoved = 0.0, neckFromChest = 0.0, handMoved = 0.0;
  for (int f = 0; f < walk->frameCount; f += 5) {
    const auto a = worldAt(*walk, f), b = worldAt(*converted, f);
    headMoved = std::max(headMoved, glm::length(a[static_cast<std::size_t>(head)] - b[static_cast<std::size_t>(head)]));
    handMoved = std::max(handMoved, glm::length(a[static_cast<std::size_t>(hand)] - b[static_cast<std::size_t>(hand)]));
    neckFromChest = std::max(neckFromChest, glm::length(b[static_cast<std::size_t>(neck)] - b[static_cast<std::size_t>(chest)]));
  }
  CHECK(neckFromChest < 1e-9);
  CHECK(headMoved < 0.03);
  CHECK(handMoved < 1e-9);
}
