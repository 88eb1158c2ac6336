// eemc classify: which emotion a clip conveys.
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <nlohmann/json.hpp>

#include <eemc/analysis/feature_context.hpp>
#include <eemc/analysis/neutral_calibration.hpp>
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
constexpr Option kOptions[] = {
    kModelsOption,
    kJsonOption,
    {"--neutral", "NEUTRAL.bvh", "read relative to this character's own neutral walk (docs/method.md, Calibration to a character)"}};
}  // namespace

// Every keyframe's reading, each with the mean of the keyframes before it as context, first: a
// non-finite one (a damaged model) is an error before anything is printed.
static Result<std::vector<Pad>> classifiedReadings(const std::vector<LmaKeyframe>& keyframes, const ModelBundle& bundle, const std::string& path) {
  FeatureContext context(bundle.classifierContextWindows());
  std::vector<Pad> readings;
  readings.reserve(keyframes.size());
  for (const LmaKeyframe& k : keyframes) {
    context.add(k.features);
    readings.push_back(bundle.classify(k.features, context.mean()));
    if (!isFiniteReading(readings.back()))
      return makeError(ErrorCode::kValidationError, path + ": the models read keyframe " + std::to_string(readings.size() - 1) +
                                                        " as a non-finite PAD (a damaged model file? " + bundle.sourcePath() + ")");
  }
  return readings;
}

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
  auto readings = classifiedReadings(*keyframes, *bundle, path);
  if (!readings) return fail(readings.error());
  NeutralCalibration calibration;
  const auto neutralPath = args.get("--neutral");
  if (neutralPath) {
    // The neutral clip passes the same checks and is read the same way as the clip itself.
    const std::string neutralFile(*neutralPath);
    auto neutral = readBvhFile(neutralFile, readOptions);
    if (!neutral) return fail(neutral.error());
    auto neutralKeyframes = analysedKeyframes(*neutral, neutralFile);
    if (!neutralKeyframes) return fail(neutralKeyframes.error());
    auto neutralReadings = classifiedReadings(*neutralKeyframes, *bundle, neutralFile);
    if (!neutralReadings) return fail(neutralReadings.error());
    ClipFinalPad neutralFinal;
    for (const Pad& r : *neutralReadings) neutralFinal.add(r);
    auto c = NeutralCalibration::fromNeutralReading(neutralFinal.value());
    if (!c) return fail(Error{c.error().code, neutralFile + ": " + c.error().message});
    calibration = *c;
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
    const Pad pad = (*readings)[i];
    live.add(pad);
    final.add(pad);
    const Pad l = calibration.apply(live.value());
    if (json)
      liveJson.push_back({k.tEnd, l.p, l.a, l.d});
    else
      std::printf("  %6.3f  %+.3f  %+.3f  %+.3f\n", k.tEnd, l.p, l.a, l.d);
  }
  const Pad pad = calibration.apply(final.value());
  const NearestLabel nearest = nearestEmotionLabel(pad);
  // The last live reading's confidence, as a game streaming the clip would see it at its end.
  const Pad lastLive = calibration.apply(live.value());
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
    if (neutralPath)
      j["calibration"] = {{"neutral", std::string(*neutralPath)}, {"offset", {calibration.offset.p, calibration.offset.a, calibration.offset.d}}};
    std::printf("%s\n", j.dump(1).c_str());
  } else {
    if (neutralPath)
      std::printf("calibrated to %s: every reading shifted by %+.3f %+.3f %+.3f\n", std::string(*neutralPath).c_str(), calibration.offset.p,
                  calibration.offset.a, calibration.offset.d);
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
