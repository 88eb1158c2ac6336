// Which joint plays which body role: the naming conventions tried automatically, and explicit maps.
#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/core/humanoid_roles.hpp>
#include <eemc/offline/sample_motion.hpp>

using namespace eemc;

namespace {
std::vector<std::string> namesOf(const char* convention) {
  for (const auto& c : roleNamingConventions())
    if (std::string(c.name) == convention) {
      std::vector<std::string> names = {"Root"};
      for (const auto& candidates : c.candidates) names.emplace_back(candidates.front());
      return names;
    }
  FAIL("no convention " << convention);
  return {};
}
}  // namespace

TEST_CASE("Roles: each known naming convention is recognised, and every role lands on its joint", "[roles]") {
  for (const char* convention : {"bandai-namco", "mixamo", "cmu"}) {
    INFO(convention);
    const std::vector<std::string> names = namesOf(convention);
    auto m = mapRolesAutomatically(names);
    REQUIRE(m.ok());
    CHECK(m->convention == convention);
    for (std::size_t r = 0; r < kRoleCount; ++r) CHECK(m->joints[r] == static_cast<int>(r) + 1);
  }
}

TEST_CASE("Roles: names match whatever their case and punctuation", "[roles]") {
  std::vector<std::string> names = namesOf("bandai-namco");
  for (auto& n : names)
    for (auto& c : n) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  names[1] = "H.I.P.S";
  auto m = mapRolesAutomatically(names);
  REQUIRE(m.ok());
  CHECK(m->joints[index(Role::kPelvis)] == 1);
}

TEST_CASE("Skeleton: roles map automatically for Bandai, CMU and Mixamo names", "[roles]") {
  const std::vector<std::string> cmu = {"Hips",          "LHipJoint", "LeftUpLeg",    "LeftLeg",  "LeftFoot",    "RightUpLeg",
                                        "RightLeg",      "RightFoot", "LowerBack",    "Spine",    "Spine1",      "Neck",
                                        "Neck1",         "Head",      "LeftShoulder", "LeftArm",  "LeftForeArm", "LeftHand",
                                        "RightShoulder", "RightArm",  "RightForeArm", "RightHand"};
  auto m = mapRolesAutomatically(cmu);
  REQUIRE(m.ok());
  CHECK(m->convention == "cmu");
  CHECK(cmu[m->joints[index(Role::kChest)]] == "Spine1");

  const std::vector<std::string> mixamo = {
      "mixamorig:Hips",        "mixamorig:Spine",    "mixamorig:Spine1",     "mixamorig:Spine2",       "mixamorig:Neck",      "mixamorig:LeftUpLeg",
      "mixamorig:LeftLeg",     "mixamorig:LeftFoot", "mixamorig:RightUpLeg", "mixamorig:RightLeg",     "mixamorig:RightFoot", "mixamorig:LeftArm",
      "mixamorig:LeftForeArm", "mixamorig:LeftHand", "mixamorig:RightArm",   "mixamorig:RightForeArm", "mixamorig:RightHand"};
  auto mx = mapRolesAutomatically(mixamo);
  REQUIRE(mx.ok());
  CHECK(mx->convention == "mixamo");
  CHECK(mixamo[mx->joints[index(Role::kChest)]] == "mixamorig:Spine2");

  const BvhClip sample = makeSampleWalk();
  CHECK(sample.skeleton.roleConvention() == "bandai-namco");
}

TEST_CASE("Skeleton: missing roles are listed; an explicit map fixes them", "[roles][errors]") {
  const std::vector<std::string> names = {"pelvis_bone", "Chest",      "Neck",       "UpperLeg_L", "UpperLeg_R", "LowerLeg_L", "LowerLeg_R", "Foot_L",
                                          "Foot_R",      "UpperArm_L", "UpperArm_R", "LowerArm_L", "LowerArm_R", "wristL",     "wristR"};
  auto m = mapRolesAutomatically(names);
  REQUIRE_FALSE(m.ok());
  CHECK_THAT(m.error().message, Catch::Contains("roles not found: pelvis, l_wrist, r_wrist"));
  // A rig without legs names exactly the six leg roles, not all fifteen.
  const std::vector<std::string> noLegs = {"Hips",       "Spine",  "Chest",      "Neck",       "Head",       "Shoulder_L", "UpperArm_L",
                                           "LowerArm_L", "Hand_L", "Shoulder_R", "UpperArm_R", "LowerArm_R", "Hand_R"};
  auto legless = mapRolesAutomatically(noLegs);
  REQUIRE_FALSE(legless.ok());
  CHECK_THAT(legless.error().message, Catch::EndsWith("roles not found: l_hip, r_hip, l_knee, r_knee, l_ankle, r_ankle"));

  std::vector<std::pair<std::string, std::string>> explicitMap;
  for (std::size_t r = 0; r < kRoleCount; ++r) explicitMap.emplace_back(std::string(kRoleNames[r]), names[r]);
  auto e = mapRolesExplicitly(names, explicitMap);
  REQUIRE(e.ok());
  CHECK(e->joints[index(Role::kLeftWrist)] == 13);

  explicitMap[0].second = "nope";
  CHECK_THAT(mapRolesExplicitly(names, explicitMap).error().message, Catch::Contains("role 'pelvis' names joint 'nope'"));
  explicitMap[0] = {"tail", "pelvis_bone"};
  CHECK_THAT(mapRolesExplicitly(names, explicitMap).error().message, Catch::Contains("unknown role 'tail'"));
  explicitMap.erase(explicitMap.begin());
  CHECK_THAT(mapRolesExplicitly(names, explicitMap).error().message, Catch::Contains("roles not found: pelvis"));
}

TEST_CASE("Roles: two joints that read as one role's name are refused, not resolved by order", "[roles][errors]") {
  // A decoy spelled with punctuation (role matching ignores it) before the real left hip.
  std::vector<std::string> names = namesOf("bandai-namco");
  names.insert(names.begin() + 2, "Upper-Leg_L");
  auto m = mapRolesAutomatically(names);
  REQUIRE_FALSE(m.ok());
  CHECK(m.error().code == ErrorCode::kValidationError);
  CHECK_THAT(m.error().message, Catch::Contains("joints 'Upper-Leg_L' and 'UpperLeg_L' both read as role l_hip") &&
                                    Catch::Contains("compared without case and punctuation"));
  // An explicit map is held to the same rule.
  std::vector<std::pair<std::string, std::string>> explicitMap;
  for (std::size_t r = 0; r < kRoleCount; ++r) explicitMap.emplace_back(std::string(kRoleNames[r]), namesOf("bandai-namco")[r + 1]);
  auto e = mapRolesExplicitly(names, explicitMap);
  REQUIRE_FALSE(e.ok());
  CHECK_THAT(e.error().message, Catch::Contains("role map: joints 'Upper-Leg_L' and 'UpperLeg_L' both read as role l_hip"));
  // Without the decoy the same names map.
  names.erase(names.begin() + 2);
  CHECK(mapRolesAutomatically(names).ok());
  CHECK(mapRolesExplicitly(names, explicitMap).ok());
}
