// eemc info: what a clip holds and how EEMC sees it.
#include <cstdio>

#include <nlohmann/json.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/offline/role_track.hpp>

#include "cli_util.hpp"
#include "commands.hpp"

namespace eemc::cli {

namespace {
constexpr Option kOptions[] = {kJsonOption};
}  // namespace

static int runInfo(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kInfoCommand);
  if (!args.error.empty()) return usageError(args.error);
  if (args.positional.size() != 1) return usageError("info takes exactly one BVH file");
  BvhReadOptions readOptions;
  if (auto e = parseBvhReadOptions(args, readOptions); !e.empty()) return usageError(e);
  const std::string& path = args.positional[0];
  auto clip = readBvhFile(path, readOptions);
  if (!clip) return fail(clip.error());
  const Skeleton& s = clip->skeleton;

  double L = 0.0;
  std::string roleProblem;
  if (!s.hasRoles())
    roleProblem = s.roleMappingError();
  else if (auto st = checkBodyScale(s, L); !st)
    roleProblem = st.error().message;

  if (args.has("--json")) {
    nlohmann::json j;
    j["file"] = path;
    j["joints"] = nlohmann::json::array();
    for (int i = 0; i < s.jointCount(); ++i) {
      nlohmann::json joint = {{"name", s.jointName(i)}, {"parent", s.parent(i)}, {"channels", s.channels(i).size()}};
      j["joints"].push_back(joint);
    }
    j["frames"] = clip->frameCount;
    j["frame_time"] = clip->frameTime;
    j["duration"] = clip->duration();
    j["metres_per_file_unit"] = clip->metresPerFileUnit;
    j["units_reason"] = clip->unitsReason;
    j["channels"] = s.channelCount();
    nlohmann::json roles = nlohmann::json::object();
    for (std::size_t r = 0; r < kRoleCount; ++r) {
      const int joint = s.roleJoint(static_cast<Role>(r));
      if (joint >= 0) roles[std::string(kRoleNames[r])] = s.jointName(joint);
    }
    j["roles"] = roles;
    j["role_convention"] = s.hasRoles() ? s.roleConvention() : "";
    if (roleProblem.empty())
      j["body_scale"] = L;
    else {
      j["body_scale"] = nullptr;
      j["role_error"] = roleProblem;
    }
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }

  std::printf("file:        %s\n", escapeControlCharacters(path).c_str());
  std::printf("joints:      %d (%d channels)\n", s.jointCount(), s.channelCount());
  for (int i = 0; i < s.jointCount(); ++i) {
    int depth = 0;
    for (int p = s.parent(i); p >= 0; p = s.parent(p)) ++depth;
    std::printf("  %*s%s\n", 2 * depth, "", escapeControlCharacters(s.jointName(i)).c_str());
  }
  std::printf("frames:      %d\n", clip->frameCount);
  std::printf("frame time:  %.7g s (%.3g fps), duration %.3f s\n", clip->frameTime, 1.0 / clip->frameTime, clip->duration());
  std::printf("units:       %.6g m per file unit (%s)\n", clip->metresPerFileUnit,
              clip->unitsReason == "given" ? "given with --units" : clip->unitsReason.c_str());
  if (s.hasRoles()) {
    std::printf("roles:       all 15 found (%s names)\n", s.roleConvention().c_str());
    for (std::size_t r = 0; r < kRoleCount; ++r)
      std::printf("  %-10s = %s\n", std::string(kRoleNames[r]).c_str(),
                  escapeControlCharacters(s.jointName(s.roleJoint(static_cast<Role>(r)))).c_str());
  } else {
    std::printf("roles:       %s\n", escapeControlCharacters(roleProblem).c_str());
  }
  if (roleProblem.empty()) std::printf("body scale:  L = %.4f m\n", L);
  return 0;
}

extern const Command kInfoCommand{"info", "FILE.bvh", "joints, frames, frame time, units, humanoid roles and body scale", kOptions, true, runInfo};

}  // namespace eemc::cli
