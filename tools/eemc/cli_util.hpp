#pragma once
// Small helpers shared by the subcommands: argument scanning and one-line errors.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <eemc/bvh/bvh.hpp>
#include <eemc/core/pad.hpp>
#include <eemc/core/result.hpp>
#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/models/model_bundle.hpp>
#include <eemc/offline/lma_clip_features.hpp>

#include "cli_options.hpp"
#include "eemc_data_dir.hpp"

namespace eemc::cli {

// Exit codes: 0 success, 1 bad input data, 2 bad usage.
inline constexpr int kExitData = 1;
inline constexpr int kExitUsage = 2;

// Messages may quote file contents and arguments: control characters are escaped before printing.
inline int fail(const Error& error) {
  std::fprintf(stderr, "eemc: error: %s\n", escapeControlCharacters(error.message).c_str());
  return kExitData;
}

inline int usageError(const std::string& message) {
  std::fprintf(stderr, "eemc: usage error: %s (see 'eemc --help')\n", escapeControlCharacters(message).c_str());
  return kExitUsage;
}

// --generator ae|direct into `mode` (unchanged when absent; the value was checked by parseArgs).
template <class Mode>
void parseGeneratorOption(const Args& args, Mode& mode) {
  if (const auto g = args.get("--generator")) mode = *g == "direct" ? Mode::kDirect : Mode::kAutoencoder;
}

// --units m|cm|mm|in|ft|METRES_PER_UNIT and --max-bvh-mb N into `options`; the problem, or empty.
inline std::string parseBvhReadOptions(const Args& args, BvhReadOptions& options) {
  if (auto u = args.get("--units")) {
    options.metresPerFileUnit = parseLengthUnit(*u);
    if (!options.metresPerFileUnit) return "--units must be m, cm, mm, in, ft, cmu or a positive number of metres per file unit";
  }
  int mb = static_cast<int>(options.maxBytes >> 20);
  args.integer("--max-bvh-mb", mb);
  options.maxBytes = static_cast<std::size_t>(mb) << 20;
  return {};
}

// "P,A,D": exactly three comma-separated numbers (range checks are the caller's).
inline bool parsePadList(const std::string& text, Pad& pad) {
  double v[3];
  std::size_t start = 0;
  for (int n = 0; n < 3; ++n) {
    const std::size_t comma = text.find(',', start);
    if ((n < 2) != (comma != std::string::npos)) return false;  // two commas, none trailing
    if (!parseNumber(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start), v[n])) return false;
    start = comma + 1;
  }
  pad = {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
  return true;
}

// What classify and edit both require of a clip, so that one refuses what the other refuses: roles
// found and laid out as on a body, a frame time of at most one feature window (1/6 s), at least one
// window of motion. Returns the clip's keyframes, computed frame by frame (no per-frame copy of the role
// positions is kept: memory stays that of the clip). Errors name `path`.
inline Result<std::vector<LmaKeyframe>> analysedKeyframes(const BvhClip& clip, const std::string& path) {
  auto failed = [&](const Error& e) { return Error{e.code, path + ": " + e.message}; };
  const Skeleton& s = clip.skeleton;
  if (!s.hasRoles()) return failed(makeError(ErrorCode::kNotFound, s.roleMappingError()));
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.4g", clip.frameTime);
  if (!(clip.frameTime <= kLmaMaxStep))
    return failed(makeError(
        ErrorCode::kInvalidArgument,
        std::string("frame time ") + seconds + " s is longer than one feature window (1/6 s): EEMC reads motion sampled 6 times a second or more"));
  double L = 0.0;
  if (auto st = checkBodyScale(s, L); !st) return failed(st.error());
  auto extractor = lmaFeatureExtractorFor(s);
  if (!extractor) return failed(extractor.error());
  const auto n = static_cast<std::size_t>(s.jointCount());
  Pose pose(s.jointCount());
  std::vector<Vec3> world(n);
  std::vector<Quat> worldRotations(n);
  PerRole<Vec3> roles;
  std::vector<LmaKeyframe> keyframes;
  for (int f = 0; f < clip.frameCount; ++f) {
    clip.poseInto(f, pose);
    forwardKinematics(s, pose, world, worldRotations);
    canonicalRolePositions(s, world, roles);
    auto closed = extractor->push(roles, clip.frameTime);
    if (!closed) return failed(makeError(closed.error().code, "frame " + std::to_string(f) + ": " + closed.error().message));
    if (*closed) keyframes.push_back(extractor->keyframe());
  }
  if (keyframes.empty()) {
    char length[64];
    std::snprintf(length, sizeof length, "%d frame%s, %.3g s", clip.frameCount, clip.frameCount == 1 ? "" : "s", clip.duration());
    return failed(makeError(ErrorCode::kInvalidArgument, std::string("the clip (") + length + ") is shorter than one feature window (1/6 s)"));
  }
  return keyframes;
}

// Whether every axis of a reading is a finite number: a model that gives anything else is damaged,
// and its reading is not reported.
inline bool isFiniteReading(const Pad& p) { return std::isfinite(p.p) && std::isfinite(p.a) && std::isfinite(p.d); }

// The shared data directory: --data, else as every program of ours finds it (eemc_data_dir.hpp).
inline std::string dataDirectory(const Args& args) {
  if (auto d = args.get("--data")) return *d;
  return tools::sharedDataDirectory();
}

// Every BVH under the data directory whose file name contains `part`, sorted; fails when there are none.
inline Result<std::vector<std::string>> findDataClips(const Args& args, std::string_view part) {
  const std::string data = dataDirectory(args);
  std::vector<std::string> clips;
  std::error_code ec;
  for (const auto& e : std::filesystem::recursive_directory_iterator(data, ec)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".bvh" && name.find(part) != std::string::npos) clips.push_back(e.path().string());
  }
  if (ec || clips.empty())
    return makeError(ErrorCode::kNotFound,
                     data + (part.empty() ? std::string(": no .bvh clips found") : ": no *" + std::string(part) + "*.bvh clips found"));
  std::sort(clips.begin(), clips.end());
  return clips;
}

// Every neutral walk (*_walk_normal_*.bvh) in the data directory.
inline Result<std::vector<std::string>> findNeutralWalks(const Args& args) { return findDataClips(args, "_walk_normal_"); }

// --emotion NAME (a preset of docs/method.md, Emotion labels, any case) or --pad P,A,D, as edit and physics take them. On a
// malformed request `exitCode` holds the status to return (the message is already printed).
struct TargetRequest {
  std::optional<Pad> pad;  // none when neither option is given
  std::string name;        // the preset's name, for --emotion
  std::optional<int> exitCode;
};
inline TargetRequest parseTargetRequest(const Args& args) {
  TargetRequest r;
  const auto emotion = args.get("--emotion"), padText = args.get("--pad");
  if (emotion) {  // parseArgs refused both
    if (auto preset = findEmotionPreset(*emotion))
      r.pad = preset->pad, r.name = std::string(preset->name);
    else
      r.exitCode = fail(preset.error());
  } else if (padText) {
    Pad p;
    if (!parsePadList(*padText, p))
      r.exitCode = usageError("--pad needs three comma-separated numbers, e.g. --pad -0.6,-0.4,-0.3");
    else if (!isValidPad(p))
      r.exitCode = fail(makeError(ErrorCode::kInvalidArgument, "--pad: every axis must be a finite number in [-1, 1]"));
    else
      r.pad = p;
  }
  return r;
}

// The model bundle manifest: --models (a directory or a manifest file), else $EEMC_MODELS, else the
// bundle shipped in this source tree.
inline std::string modelBundlePath(const std::optional<std::string>& given) {
  std::string p;
  if (given)
    p = *given;
  else if (const char* env = std::getenv("EEMC_MODELS"); env && *env)
    p = env;
  else
    p = std::string(EEMC_SOURCE_DIR) + "/models";
  if (std::filesystem::is_directory(p)) p += "/eemc-models.json";
  return p;
}

// A path as generated documents print it: relative to this source tree when it lies inside it (so a
// regenerated page does not carry the machine's directory layout), otherwise as given.
inline std::string pathForDocs(const std::filesystem::path& p) {
  std::error_code ec;
  const std::filesystem::path source = std::filesystem::weakly_canonical(EEMC_SOURCE_DIR, ec);
  const std::filesystem::path full = ec ? p : std::filesystem::weakly_canonical(p, ec);
  if (!ec) {
    const std::filesystem::path relative = full.lexically_relative(source);
    if (!relative.empty() && *relative.begin() != "..") return relative.generic_string();
  }
  return p.string();
}

// The bundle named by --models (see modelBundlePath), loaded once and shareable between controllers.
inline Result<std::shared_ptr<const ModelBundle>> loadSharedModels(const Args& args) {
  auto bundle = eemc::loadModelBundle(modelBundlePath(args.get("--models")));
  if (!bundle) return bundle.error();
  return std::make_shared<const ModelBundle>(std::move(bundle).value());
}

}  // namespace eemc::cli
