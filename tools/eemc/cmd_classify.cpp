// eemc classify: which emotion a clip conveys.
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <nlohmann/json.hpp>

#include <eemc/analysis/feature_context.hpp>
#include <eemc/analysis/pad_estimate.hpp>
#include <eemc/analysis/stream_classifier.hpp>
#include <eemc/bvh/bvh.hpp>
#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/models/model_bundle.hpp>
#include <eemc/offline/lma_clip_features.hpp>

#include "cli_util.hpp"
#include "commands.hpp"

namespace eemc::cli {

namespace {
constexpr Option kOptions[] = {kModelsOption, kJsonOption};
}  // namespace

static int runClassify(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kClassifyCommand);
  if (!args.error.empty()) return usageError(args.error);
  if (args.positional.size() != 1) return usageError("classify takes exactly one BVH file");
  BvhReadOptions readOptions;
  if (auto e = parseBvhReadOptions(args, readOptions); !e.empty()) return usageError(e);
  auto bundle = eemc::loadModelBundle(modelBundlePath(args.get("--models")));
  if (!bundle) return fail(bundle.error());
  const std::string& path = args.positional[0];
  auto clip = readBvhFile(path, readOptions);
  if (!clip) return fail(clip.error());
  auto keyframes = analysedKeyframes(*clip, path);
  if (!keyframes) return fail(keyframes.error());

  // Every reading first: a non-finite one (a damaged model) is an error before anything is printed.
  FeatureContext context(bundle->classifierContextWindows());
  std::vector<Pad> readings;
  readings.reserve(keyframes->size());
  for (const LmaKeyframe& k : *keyframes) {
    context.add(k.features);
    readings.push_back(bundle->classify(k.features, context.mean()));
    if (!isFiniteReading(readings.back()))
      return fail(makeError(ErrorCode::kValidationError, path + ": the models read keyframe " + std::to_string(readings.size() - 1) +
                                                             " as a non-finite PAD (a damaged model file? " + bundle->sourcePath() + ")"));
  }
  LivePadEstimate live;
  ClipFinalPad final;
  nlohmann::json liveJson = nlohmann::json::array();
  const bool json = args.has("--json");
  if (!json)
    std::printf("file: %s\nlive estimate (mean of the last %zu windows):\n       t       P       A       D\n", path.c_str(),
                LivePadEstimate::kWindow);
  for (std::size_t i = 0; i < keyframes->size(); ++i) {
    const LmaKeyframe& k = (*keyframes)[i];
    const Pad pad = readings[i];
    live.add(pad);
    final.add(pad);
    const Pad l = live.value();
    if (json)
      liveJson.push_back({k.tEnd, l.p, l.a, l.d});
    else
      std::printf("  %6.3f  %+.3f  %+.3f  %+.3f\n", k.tEnd, l.p, l.a, l.d);
  }
  const Pad pad = final.value();
  const NearestLabel nearest = nearestEmotionLabel(pad);
  // The last live reading's confidence, as a game streaming the clip would see it at its end.
  const Pad lastLive = live.value();
  const NearestLabel liveNearest = nearestEmotionLabel(lastLive);
  const std::string liveLabel(liveNearest.label->display);
  const bool finished = live.count() >= LivePadEstimate::kWindow;
  const double margin = live.count() > 0 ? labelMargin(lastLive, liveNearest) : 0.0, spread = live.spread(), finalMargin = labelMargin(pad, nearest);
  const bool sure = finished && margin >= kSureLabelMargin;
  if (json) {
    nlohmann::json j;
    j["file"] = path;
    j["pad"] = {pad.p, pad.a, pad.d};
    j["label"] = std::string(nearest.label->key);
    j["display"] = std::string(nearest.label->display);
    j["distance"] = nearest.distance;
    j["windows"] = keyframes->size();
    j["final_label_margin"] = finalMargin;
    j["live_end"] = {
        {"pad", {lastLive.p, lastLive.a, lastLive.d}}, {"label", liveLabel}, {"label_margin", margin}, {"spread", spread}, {"sure", sure}};
    j["live"] = liveJson;
    std::printf("%s\n", j.dump(1).c_str());
  } else {
    std::printf("windows: %zu\nclip-final PAD: %+.3f %+.3f %+.3f\nnearest label: %s (%s), distance %.3f, label margin %.3f\n", keyframes->size(),
                pad.p, pad.a, pad.d, std::string(nearest.label->display).c_str(), std::string(nearest.label->key).c_str(), nearest.distance,
                finalMargin);
    char verdict[64];
    if (sure)
      std::snprintf(verdict, sizeof verdict, "sure");
    else if (finished)
      std::snprintf(verdict, sizeof verdict, "not sure (margin below %.2f)", kSureLabelMargin);
    else
      std::snprintf(verdict, sizeof verdict, "not finished (fewer than %zu keyframes)", LivePadEstimate::kWindow);
    std::printf("live reading at the end: %s, label margin %.3f, spread %.3f: %s\n", liveLabel.c_str(), margin, spread, verdict);
  }
  return 0;
}

extern const Command kClassifyCommand{"classify", "FILE.bvh", "clip-final PAD, nearest emotion, live estimate per keyframe",
                                      kOptions,   true,       runClassify};

}  // namespace eemc::cli
