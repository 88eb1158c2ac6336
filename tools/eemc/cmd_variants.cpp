// eemc variants: how the classifier's reading of each labelled clip moves when the same motion is
// mirrored, played backwards, played faster or slower, walked along a circle, started two frames later
// (its keyframe windows at another point of the gait cycle), or read through another rig's choice of
// joints or units.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/models/model_bundle.hpp>
#include <eemc/offline/clip_classification.hpp>
#include <eemc/offline/expression_learning.hpp>
#include <eemc/offline/role_track.hpp>
#include <eemc/offline/role_track_variants.hpp>

#include "cli_util.hpp"
#include "commands.hpp"

namespace eemc::cli {

namespace {

constexpr Option kOptions[] = {
    kDataOption,
    kModelsOption,
    kJsonOption,
    {"--limit", "N", "only the first N labelled clips (0: all)", OptionKind::kInteger, 0, 1000000},
    {"--tolerance", "X", "a variant agrees when every PAD axis is within X of the original's (default 0.1)", OptionKind::kNumber, 0.0, 2.0}};

// Motion variants act on the role track; rig variants on the skeleton the track is read through.
constexpr const char* kMotionVariants[] = {"mirrored", "reversed", "tempo:0.85", "tempo:1.15", "turning:0.6", "delayed:2"};
struct RigVariant {
  const char* name;
  const char* help;
};
constexpr RigVariant kRigVariants[] = {
    {"chest-on-spine", "the chest role on the lower spine joint (Spine, 9 cm below Chest), as rigs with one spine joint map it"},
    {"shoulders-on-clavicles", "the shoulder roles on the clavicle joints (Shoulder_L/R) instead of the upper arms"},
    {"inches", "the clip written in inches and read back with unit detection"},
};

Result<RoleTrack> rigVariant(const BvhClip& clip, std::string_view name) {
  BvhClip c = clip;
  if (name == "inches") {
    c.setFileUnits(0.0254);
    auto back = readBvhString(writeBvhString(c), "inches variant");
    if (!back) return back.error();
    return roleTrackOf(*back);
  }
  std::vector<std::pair<std::string, std::string>> roles;
  for (std::size_t r = 0; r < kRoleCount; ++r)
    roles.emplace_back(std::string(kRoleNames[r]), c.skeleton.jointName(c.skeleton.roleJoint(static_cast<Role>(r))));
  auto set = [&](Role r, const char* joint) { roles[index(r)].second = joint; };
  if (name == "chest-on-spine")
    set(Role::kChest, "Spine");
  else if (name == "shoulders-on-clavicles")
    set(Role::kLeftShoulder, "Shoulder_L"), set(Role::kRightShoulder, "Shoulder_R");
  if (Status s = c.skeleton.setRoleMap(roles); !s) return s.error();
  return roleTrackOf(c);
}

struct Tally {
  std::string name;
  std::vector<double> maxDiffs;  // per clip: the largest PAD axis change against the original
  int within = 0, sameLabel = 0, rightLabel = 0;
  int walks = 0, walksWithin = 0;  // the same for walks alone (runs and dashes change more, backwards)
  void add(const Pad& original, const Pad& v, double tolerance, std::size_t truth, bool walk) {
    const double d = std::max({std::abs(v.p - original.p), std::abs(v.a - original.a), std::abs(v.d - original.d)});
    maxDiffs.push_back(d);
    within += d <= tolerance ? 1 : 0;
    walks += walk ? 1 : 0;
    walksWithin += walk && d <= tolerance ? 1 : 0;
    const std::string_view label = nearestEmotionLabel(v).label->display;
    sameLabel += label == nearestEmotionLabel(original).label->display ? 1 : 0;
    rightLabel += label == kEmotionLabels[truth].display ? 1 : 0;
  }
  int clips() const { return static_cast<int>(maxDiffs.size()); }
  double mean() const { return maxDiffs.empty() ? 0.0 : std::accumulate(maxDiffs.begin(), maxDiffs.end(), 0.0) / clips(); }
  double worst() const { return maxDiffs.empty() ? 0.0 : *std::max_element(maxDiffs.begin(), maxDiffs.end()); }
  double median() const {
    if (maxDiffs.empty()) return 0.0;
    std::vector<double> sorted = maxDiffs;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    return sorted[sorted.size() / 2];
  }
};

double percent(int n, int of) { return of > 0 ? 100.0 * n / of : 0.0; }

// Every labelled clip read by the classifier as it is and as each variant, tallied per variant.
class VariantSurvey {
 public:
  VariantSurvey(const ModelBundle& bundle, const BvhReadOptions& readOptions, double tolerance)
      : bundle_(bundle), readOptions_(readOptions), tolerance_(tolerance) {
    for (const char* v : kMotionVariants) tallies_.push_back(Tally{v, {}});
    for (const RigVariant& v : kRigVariants) tallies_.push_back(Tally{v.name, {}});
  }

  // One clip of the data; a clip whose style has no label is counted and left out.
  Status add(const std::string& path) {
    const std::string stem = std::filesystem::path(path).stem().string();
    auto name = parseDatasetClipName(stem);
    auto label = name ? labelOfStyle(name->style) : std::nullopt;
    if (!label) {
      ++unlabelled_;
      return {};
    }
    auto clip = readBvhFile(path, readOptions_);
    if (!clip) return clip.error();
    auto track = roleTrackOf(*clip);
    if (!track) return makeError(track.error().code, path + ": " + track.error().message);
    auto original = classifyClipFinal(*track, bundle_);
    if (!original) return makeError(original.error().code, path + ": " + original.error().message);
    const bool walk = name->content == "walk";
    originals_.add(*original, *original, tolerance_, *label, walk);
    std::size_t t = 0;
    for (const char* v : kMotionVariants) {
      auto variant = roleTrackVariant(*track, v);
      auto pad = variant ? classifyClipFinal(*variant, bundle_) : Result<Pad>(variant.error());
      if (!pad) return makeError(pad.error().code, path + " (" + v + "): " + pad.error().message);
      tallies_[t++].add(*original, *pad, tolerance_, *label, walk);
    }
    for (const RigVariant& v : kRigVariants) {
      auto variant = rigVariant(*clip, v.name);
      auto pad = variant ? classifyClipFinal(*variant, bundle_) : Result<Pad>(variant.error());
      if (!pad) return makeError(pad.error().code, path + " (" + v.name + "): " + pad.error().message);
      tallies_[t++].add(*original, *pad, tolerance_, *label, walk);
    }
    return {};
  }

  const Tally& originals() const { return originals_; }

  void printJson() const {
    nlohmann::json j;
    j["clips"] = originals_.clips();
    j["tolerance"] = tolerance_;
    j["original_right_label"] = percent(originals_.rightLabel, originals_.clips()) / 100.0;
    for (const Tally& t : tallies_)
      j["variants"].push_back({{"name", t.name},
                               {"within_tolerance", percent(t.within, t.clips()) / 100.0},
                               {"walks", t.walks},
                               {"walks_within_tolerance", percent(t.walksWithin, t.walks) / 100.0},
                               {"median_max_axis_change", t.median()},
                               {"mean_max_axis_change", t.mean()},
                               {"worst_max_axis_change", t.worst()},
                               {"same_label", percent(t.sameLabel, t.clips()) / 100.0},
                               {"right_label", percent(t.rightLabel, t.clips()) / 100.0}});
    std::printf("%s\n", j.dump(1).c_str());
  }

  void printTable() const {
    std::printf(
        "%d labelled clips (%d unlabelled left out); the original readings name the right label for %.1f %%.\n"
        "Per variant: clips whose clip-final PAD stays within %.2f on every axis (all clips, and the walks\n"
        "alone), the largest axis change (median, mean, worst), and how often the nearest label stays the\n"
        "same and is right.\n\n",
        originals_.clips(), unlabelled_, percent(originals_.rightLabel, originals_.clips()), tolerance_);
    std::printf("| variant | within %.2f | walks within | median | mean | worst | same label | right label |\n|---|---|---|---|---|---|---|---|\n",
                tolerance_);
    for (const Tally& t : tallies_)
      std::printf("| %s | %.1f %% | %.1f %% | %.3f | %.3f | %.3f | %.1f %% | %.1f %% |\n", t.name.c_str(), percent(t.within, t.clips()),
                  percent(t.walksWithin, t.walks), t.median(), t.mean(), t.worst(), percent(t.sameLabel, t.clips()),
                  percent(t.rightLabel, t.clips()));
    std::printf("\nRig variants:\n");
    for (const RigVariant& v : kRigVariants) std::printf("  %s: %s\n", v.name, v.help);
  }

 private:
  const ModelBundle& bundle_;
  const BvhReadOptions& readOptions_;
  double tolerance_;
  std::vector<Tally> tallies_;
  Tally originals_{"original", {}};
  int unlabelled_ = 0;
};

}  // namespace

static int runVariants(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kVariantsCommand);
  if (!args.error.empty()) return usageError(args.error);
  if (!args.positional.empty()) return usageError("variants takes no files: it reads every labelled clip of --data");
  BvhReadOptions readOptions;
  if (auto e = parseBvhReadOptions(args, readOptions); !e.empty()) return usageError(e);
  double tolerance = 0.1;
  int limitArg = 0;
  args.number("--tolerance", tolerance);
  args.integer("--limit", limitArg);
  const auto limit = static_cast<std::size_t>(limitArg);
  auto bundle = eemc::loadModelBundle(modelBundlePath(args.get("--models")));
  if (!bundle) return fail(bundle.error());
  auto paths = findDataClips(args, "");
  if (!paths) return fail(paths.error());

  VariantSurvey survey(*bundle, readOptions, tolerance);
  for (const std::string& path : *paths) {
    if (limit > 0 && static_cast<std::size_t>(survey.originals().clips()) >= limit) break;
    if (Status st = survey.add(path); !st) return fail(st.error());
  }
  if (survey.originals().clips() == 0) return fail(makeError(ErrorCode::kNotFound, dataDirectory(args) + ": no labelled clips"));
  if (args.has("--json"))
    survey.printJson();
  else
    survey.printTable();
  return 0;
}

extern const Command kVariantsCommand{
    "variants",
    "",
    "the classifier's reading of each labelled clip beside its mirrored, backward, retimed, turning, delayed and re-rigged variants",
    kOptions,
    true,
    runVariants};

}  // namespace eemc::cli
