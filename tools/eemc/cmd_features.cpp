// eemc features: the lma-v1 features of every keyframe of a clip, as CSV.
#include <cstdio>

#include <eemc/bvh/bvh.hpp>
#include <eemc/offline/lma_clip_features.hpp>
#include <eemc/offline/role_track.hpp>
#include <eemc/offline/role_track_variants.hpp>

#include "cli_output.hpp"
#include "cli_util.hpp"
#include "commands.hpp"

namespace eemc::cli {

namespace {
constexpr Option kOptions[] = {{"--output", "OUT.csv", "write the CSV there (default: standard output)", OptionKind::kText, 0, 0, {}, "-o"},
                               {"--variant", "NAME",
                                "features of a constructed variant of the clip: mirrored, reversed, tempo:R (R times as fast), turning:W (W rad/s), "
                                "delayed:K (K frames later)"}};
}  // namespace

static int runFeatures(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kFeaturesCommand);
  if (!args.error.empty()) return usageError(args.error);
  if (args.positional.size() != 1) return usageError("features takes exactly one BVH file");
  BvhReadOptions readOptions;
  if (auto e = parseBvhReadOptions(args, readOptions); !e.empty()) return usageError(e);
  const std::string& path = args.positional[0];
  auto clip = readBvhFile(path, readOptions);
  if (!clip) return fail(clip.error());
  auto track = roleTrackOf(*clip);
  if (!track) return fail(makeError(track.error().code, path + ": " + track.error().message));
  if (auto v = args.get("--variant")) {
    auto variant = roleTrackVariant(*track, *v);
    if (!variant) return usageError("--variant: " + variant.error().message);
    *track = std::move(*variant);
  }
  auto keys = extractClipFeatures(*track);
  // Reader errors already name the file; extraction errors (roles, frames) do not.
  if (!keys) return fail(makeError(keys.error().code, path + ": " + keys.error().message));

  const auto out = args.get("--output");
  if (!out) {
    const std::string csv = formatLmaCsv(*keys);
    std::fwrite(csv.data(), 1, csv.size(), stdout);
    return std::fflush(stdout) == 0 ? 0 : fail(makeError(ErrorCode::kIoError, "stdout: write failed"));
  }
  if (Status s = writeOutputFile(*out, formatLmaCsv(*keys)); !s) return fail(s.error());
  return 0;
}

extern const Command kFeaturesCommand{"features", "FILE.bvh", "the lma-v1 features of every 1/6 s keyframe, as CSV", kOptions, true, runFeatures};

}  // namespace eemc::cli
