#pragma once
// The 15 humanoid roles (docs/method.md, Skeleton and roles) and the mapping of a skeleton's joint names onto them.
#include <array>
#include <cctype>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <eemc/core/result.hpp>

namespace eemc {

enum class Role : std::uint8_t {
  kPelvis,
  kChest,
  kNeck,
  kLeftHip,
  kRightHip,
  kLeftKnee,
  kRightKnee,
  kLeftAnkle,
  kRightAnkle,
  kLeftShoulder,
  kRightShoulder,
  kLeftElbow,
  kRightElbow,
  kLeftWrist,
  kRightWrist,
};
inline constexpr std::size_t kRoleCount = 15;

inline constexpr std::array<std::string_view, kRoleCount> kRoleNames = {"pelvis",     "chest",   "neck",    "l_hip",   "r_hip",
                                                                        "l_knee",     "r_knee",  "l_ankle", "r_ankle", "l_shoulder",
                                                                        "r_shoulder", "l_elbow", "r_elbow", "l_wrist", "r_wrist"};

constexpr std::size_t index(Role r) { return static_cast<std::size_t>(r); }
constexpr std::string_view roleName(Role r) { return kRoleNames[index(r)]; }

// Role -> joint index in some skeleton; -1 while unmapped.
using RoleMap = std::array<int, kRoleCount>;
// Anything indexed by role (positions, rotations, flags).
template <class T>
using PerRole = std::array<T, kRoleCount>;

namespace detail {
inline std::string lowerAlnum(std::string_view s) {
  std::string out;
  for (char c : s)
    if (std::isalnum(static_cast<unsigned char>(c))) out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}
}  // namespace detail

// Naming conventions recognised automatically. Names are compared case-insensitively with
// everything but letters and digits removed (so "mixamorig:LeftUpLeg" == "mixamorigleftupleg").
struct RoleNamingConvention {
  const char* name;
  std::array<std::vector<std::string_view>, kRoleCount> candidates;
};

inline const std::vector<RoleNamingConvention>& roleNamingConventions() {
  static const std::vector<RoleNamingConvention> conventions = {
      {"bandai-namco",
       {{{"Hips"},
         {"Chest"},
         {"Neck"},
         {"UpperLeg_L"},
         {"UpperLeg_R"},
         {"LowerLeg_L"},
         {"LowerLeg_R"},
         {"Foot_L"},
         {"Foot_R"},
         {"UpperArm_L"},
         {"UpperArm_R"},
         {"LowerArm_L"},
         {"LowerArm_R"},
         {"Hand_L"},
         {"Hand_R"}}}},
      // Mixamo, with or without the "mixamorig:" prefix; tried before CMU because Mixamo also has Spine1.
      {"mixamo",
       {{{"mixamorig:Hips", "Hips"},
         {"mixamorig:Spine2", "Spine2"},
         {"mixamorig:Neck", "Neck"},
         {"mixamorig:LeftUpLeg", "LeftUpLeg"},
         {"mixamorig:RightUpLeg", "RightUpLeg"},
         {"mixamorig:LeftLeg", "LeftLeg"},
         {"mixamorig:RightLeg", "RightLeg"},
         {"mixamorig:LeftFoot", "LeftFoot"},
         {"mixamorig:RightFoot", "RightFoot"},
         {"mixamorig:LeftArm", "LeftArm"},
         {"mixamorig:RightArm", "RightArm"},
         {"mixamorig:LeftForeArm", "LeftForeArm"},
         {"mixamorig:RightForeArm", "RightForeArm"},
         {"mixamorig:LeftHand", "LeftHand"},
         {"mixamorig:RightHand", "RightHand"}}}},
      // CMU (as converted by the cgspeed/Bruderlin BVH releases). CMU has no Chest: the upper spine joint plays it.
      {"cmu",
       {{{"Hips"},
         {"Spine1", "UpperBack"},
         {"Neck", "Neck1"},
         {"LeftUpLeg"},
         {"RightUpLeg"},
         {"LeftLeg"},
         {"RightLeg"},
         {"LeftFoot"},
         {"RightFoot"},
         {"LeftArm"},
         {"RightArm"},
         {"LeftForeArm"},
         {"RightForeArm"},
         {"LeftHand"},
         {"RightHand"}}}},
  };
  return conventions;
}

struct RoleMapping {
  RoleMap joints{};
  std::string convention;  // which convention matched, or "explicit"
};

namespace detail {
// The joints whose names match `wanted`, compared as role matching compares them (lowerAlnum): the
// first, and a second when there is one (-1 when there is not).
struct JointMatch {
  int first = -1, second = -1;
};
inline JointMatch findJoints(std::span<const std::string> jointNames, std::string_view wanted) {
  const std::string key = lowerAlnum(wanted);
  JointMatch m;
  for (std::size_t j = 0; j < jointNames.size() && m.second < 0; ++j)
    if (lowerAlnum(jointNames[j]) == key) (m.first < 0 ? m.first : m.second) = static_cast<int>(j);
  return m;
}
inline int findJoint(std::span<const std::string> jointNames, std::string_view wanted) { return findJoints(jointNames, wanted).first; }

// Two joints that read as one role's name: which of them plays the role cannot be told from the names.
inline Error ambiguousRoleError(std::span<const std::string> jointNames, const JointMatch& m, std::size_t role, std::string_view context) {
  const auto name = [&](int j) { return escapeControlCharacters(jointNames[static_cast<std::size_t>(j)]); };
  return makeError(ErrorCode::kValidationError, std::string(context) + ": joints '" + name(m.first) + "' and '" + name(m.second) +
                                                    "' both read as role " + std::string(kRoleNames[role]) +
                                                    " (names are compared without case and punctuation); rename one or map the roles explicitly");
}

inline Error missingRolesError(const RoleMap& map, std::string_view context) {
  std::string missing;
  for (std::size_t r = 0; r < kRoleCount; ++r)
    if (map[r] < 0) missing += (missing.empty() ? "" : ", ") + std::string(kRoleNames[r]);
  return makeError(ErrorCode::kNotFound, std::string(context) + ": roles not found: " + missing);
}
}  // namespace detail

// Tries every known convention; the one that maps all 15 roles wins. On failure the error lists
// the roles the best convention could not find.
inline Result<RoleMapping> mapRolesAutomatically(std::span<const std::string> jointNames) {
  RoleMap best{};
  best.fill(-1);
  int bestFound = -1;
  std::string bestName;
  for (const auto& conv : roleNamingConventions()) {
    RoleMap map{};
    int found = 0;
    std::optional<Error> ambiguous;
    for (std::size_t r = 0; r < kRoleCount; ++r) {
      map[r] = -1;
      for (auto candidate : conv.candidates[r]) {
        const detail::JointMatch m = detail::findJoints(jointNames, candidate);
        if (m.second >= 0 && !ambiguous)
          ambiguous = detail::ambiguousRoleError(jointNames, m, r, std::string("automatic role mapping (") + conv.name + " names)");
        map[r] = m.first;
        if (map[r] >= 0) break;
      }
      found += map[r] >= 0;
    }
    if (found == static_cast<int>(kRoleCount)) {
      if (ambiguous) return *ambiguous;
      return RoleMapping{map, conv.name};
    }
    if (found > bestFound) {
      bestFound = found;
      best = map;
      bestName = conv.name;
    }
  }
  return detail::missingRolesError(best, "automatic role mapping (closest convention: " + bestName + ")");
}

// Explicit mapping: pairs of (role name as in kRoleNames, joint name).
inline Result<RoleMapping> mapRolesExplicitly(std::span<const std::string> jointNames,
                                              std::span<const std::pair<std::string, std::string>> roleToJoint) {
  RoleMap map{};
  map.fill(-1);
  for (const auto& [role, joint] : roleToJoint) {
    std::size_t r = 0;
    while (r < kRoleCount && kRoleNames[r] != role) ++r;
    if (r == kRoleCount) return makeError(ErrorCode::kNotFound, "role map: unknown role '" + role + "'");
    const detail::JointMatch m = detail::findJoints(jointNames, joint);
    if (m.second >= 0) return detail::ambiguousRoleError(jointNames, m, r, "role map");
    map[r] = m.first;
    if (map[r] < 0)
      return makeError(ErrorCode::kNotFound, "role map: role '" + role + "' names joint '" + joint + "', which the skeleton does not have");
  }
  for (std::size_t r = 0; r < kRoleCount; ++r)
    if (map[r] < 0) return detail::missingRolesError(map, "explicit role map");
  return RoleMapping{map, "explicit"};
}

}  // namespace eemc
