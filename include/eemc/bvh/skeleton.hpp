#pragma once
// The bundled skeleton type: an immutable joint hierarchy (parents before children) with rest
// offsets, BVH channel layout and the humanoid role map. Build one with Skeleton::create(), which
// validates everything once, so the runtime never re-checks.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_set>
#include <utility>
#include <vector>

#include <eemc/core/heading_frame.hpp>
#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/math.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/core/result.hpp>

namespace eemc {

enum class Channel : std::uint8_t { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

inline constexpr std::string_view channelName(Channel c) {
  constexpr std::string_view names[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
  return names[static_cast<int>(c)];
}
inline std::optional<Channel> parseChannelName(std::string_view s) {
  for (int i = 0; i < 6; ++i)
    if (channelName(static_cast<Channel>(i)) == s) return static_cast<Channel>(i);
  return std::nullopt;
}
inline constexpr bool isRotation(Channel c) { return c >= Channel::kXrotation; }
inline constexpr int axisOf(Channel c) { return static_cast<int>(c) % 3; }

// Editable description of one joint (the offline form).
struct JointDesc {
  std::string name;
  int parent = -1;                // -1 for the root; must be smaller than this joint's index
  Vec3 restOffset{0.0};           // local translation in the rest pose, skeleton units
  std::vector<Channel> channels;  // BVH channel layout, in file order (may be empty)
  std::optional<Vec3> endSite;    // BVH "End Site" offset, kept for writing back
};

class Skeleton {
 public:
  Skeleton() = default;

  // Validates names (non-empty, unique), parent order, finite offsets and channel layout (each
  // channel at most once). Roles are mapped automatically when the names allow it; otherwise the
  // skeleton is still usable for I/O and roleMappingError() says which roles are missing.
  static Result<Skeleton> create(std::vector<JointDesc> joints, CanonicalFrame frame = {}) {
    if (joints.empty()) return makeError(ErrorCode::kValidationError, "skeleton has no joints");
    std::unordered_set<std::string> seen;
    for (std::size_t j = 0; j < joints.size(); ++j) {
      const auto& d = joints[j];
      const std::string where = "joint " + std::to_string(j) + " '" + d.name + "'";
      if (d.name.empty()) return makeError(ErrorCode::kValidationError, "joint " + std::to_string(j) + " has an empty name");
      if (!seen.insert(d.name).second) return makeError(ErrorCode::kValidationError, "duplicate joint name '" + d.name + "'");
      if (j == 0 && d.parent != -1) return makeError(ErrorCode::kValidationError, where + ": the first joint must be the root (parent -1)");
      if (j > 0 && (d.parent < 0 || d.parent >= static_cast<int>(j)))
        return makeError(ErrorCode::kValidationError, where + ": parent " + std::to_string(d.parent) + " must be a joint listed before it");
      if (!isFinite(d.restOffset)) return makeError(ErrorCode::kValidationError, where + ": rest offset is not finite");
      unsigned mask = 0;
      for (Channel c : d.channels) {
        const unsigned bit = 1u << static_cast<int>(c);
        if (mask & bit) return makeError(ErrorCode::kValidationError, where + ": channel " + std::string(channelName(c)) + " listed twice");
        mask |= bit;
      }
    }
    if (!(frame.metresPerUnit > 0.0) || !std::isfinite(frame.metresPerUnit))
      return makeError(ErrorCode::kValidationError, "skeleton units: metres per unit must be positive and finite");

    Skeleton s;
    s.frame_ = frame;
    s.joints_ = std::move(joints);
    s.channelOffsets_.reserve(s.joints_.size());
    for (const auto& d : s.joints_) {
      s.channelOffsets_.push_back(s.channelCount_);
      s.channelCount_ += static_cast<int>(d.channels.size());
    }
    s.names_.reserve(s.joints_.size());
    for (const auto& d : s.joints_) s.names_.push_back(d.name);
    auto mapping = mapRolesAutomatically(s.names_);
    if (mapping) {
      if (auto st = s.adoptRoles(mapping.value()); !st) s.roleError_ = st.error().message;
    } else {
      s.roleError_ = mapping.error().message;
    }
    return s;
  }

  // Replaces the role map by an explicit one: pairs of (role name, joint name). A map whose roles do not
  // lie on a body (validateRoleLayout) is refused, and the previous one kept.
  Status setRoleMap(std::span<const std::pair<std::string, std::string>> roleToJoint) {
    auto mapping = mapRolesExplicitly(names_, roleToJoint);
    if (!mapping) return mapping.error();
    Skeleton trial = *this;
    if (auto st = trial.adoptRoles(mapping.value()); !st) return st;
    *this = std::move(trial);
    return {};
  }

  int jointCount() const { return static_cast<int>(joints_.size()); }
  int parent(int j) const { return joints_[static_cast<std::size_t>(j)].parent; }
  const Vec3& restOffset(int j) const { return joints_[static_cast<std::size_t>(j)].restOffset; }
  const std::string& jointName(int j) const { return joints_[static_cast<std::size_t>(j)].name; }
  std::span<const std::string> jointNames() const { return names_; }
  const JointDesc& joint(int j) const { return joints_[static_cast<std::size_t>(j)]; }
  std::span<const Channel> channels(int j) const { return joints_[static_cast<std::size_t>(j)].channels; }
  int channelOffset(int j) const { return channelOffsets_[static_cast<std::size_t>(j)]; }
  int channelCount() const { return channelCount_; }
  int findJoint(std::string_view name) const {
    for (int j = 0; j < jointCount(); ++j)
      if (joints_[static_cast<std::size_t>(j)].name == name) return j;
    return -1;
  }

  bool hasRoles() const { return hasRoles_; }
  int roleJoint(Role r) const { return roles_[index(r)]; }
  const RoleMap& roleMap() const { return roles_; }
  const std::string& roleConvention() const { return roleConvention_; }
  const std::string& roleMappingError() const { return roleError_; }

  const CanonicalFrame& canonicalFrame() const { return frame_; }
  Axis upAxis() const { return frame_.up; }
  double metresPerUnit() const { return frame_.metresPerUnit; }

 private:
  // Takes the mapping when its roles lie on a body (chains, proportions); otherwise keeps none.
  Status adoptRoles(const RoleMapping& m) {
    roles_ = m.joints;
    if (auto st = validateRoleLayout(*this); !st) {
      roles_.fill(-1);
      return st;
    }
    roleConvention_ = m.convention;
    hasRoles_ = true;
    roleError_.clear();
    return {};
  }

  std::vector<JointDesc> joints_;
  std::vector<std::string> names_;
  std::vector<int> channelOffsets_;
  int channelCount_ = 0;
  CanonicalFrame frame_;
  RoleMap roles_ = [] {
    RoleMap m{};
    m.fill(-1);
    return m;
  }();
  bool hasRoles_ = false;
  std::string roleConvention_;
  std::string roleError_ = "roles not mapped";
};

}  // namespace eemc
