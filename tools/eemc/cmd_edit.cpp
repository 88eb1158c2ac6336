// eemc edit: restyles a clip toward an emotion, offline.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <nlohmann/json.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/offline/clip_classification.hpp>
#include <eemc/offline/clip_restyler.hpp>

#include "cli_output.hpp"
#include "cli_util.hpp"
#include "commands.hpp"

namespace eemc::cli {

namespace {
constexpr Option kOptions[] = {required(kEmotionOption),
                               required(kPadOption),
                               kOutBvhOption,
                               {"--intensity", "X", "how much of the edit is applied", OptionKind::kNumber, 0.0, 1.0},
                               kGeneratorOption,
                               kEffortOption,
                               kExpressionOption,
                               {"--kernel-width", "W", "the expression layer's kernel over the label table, PAD units (default: the layer's own)",
                                OptionKind::kNumber, ExpressionLayer::kMinKernelWidth, ExpressionLayer::kMaxKernelWidth},
                               kTempoOption,
                               kModelsOption,
                               kJsonOption};
}  // namespace

namespace {
nlohmann::json padJson(const Pad& p) { return {p.p, p.a, p.d}; }

// What `eemc edit` reports on: the restyled clip and how it was made.
struct EditReport {
  std::string input, output;
  Pad target;
  std::string targetName;
  const ControllerSettings& settings;
  bool tempo = false;  // the suggested tempo applied
  double restyleMs = 0.0;
  const RestyleResult& r;
};

// The suggested tempo applied to the edit; "after" then reads the clip as written: retiming changes
// what the classifier sees (speeds, strides).
Status applySuggestedTempo(RestyleResult& restyled, const ModelBundle& models, const std::string& out) {
  auto retimed = applyTempo(restyled.clip, restyled.tempo);
  if (!retimed) return retimed.error();
  restyled.clip = std::move(retimed).value();
  auto afterTempo = classifyClipFinal(restyled.clip, models);
  if (!afterTempo) return Error{afterTempo.error().code, out + ": " + afterTempo.error().message};
  restyled.after = *afterTempo;
  return {};
}

void printEditJson(const EditReport& rep) {
  const RestyleResult& r = rep.r;
  const ControllerSettings& settings = rep.settings;
  const Pad before = r.before, after = r.after;
  const NearestLabel nb = nearestEmotionLabel(before), na = nearestEmotionLabel(after);
  nlohmann::json j;
  j["input"] = rep.input;
  j["output"] = rep.output;
  j["target"] = padJson(rep.target);
  if (!rep.targetName.empty()) j["emotion"] = rep.targetName;
  j["intensity"] = settings.intensity;
  j["generator"] = settings.synthesis.generator == GeneratorMode::kDirect ? "direct" : "ae";
  nlohmann::json coeffs = nlohmann::json::object();
  for (std::size_t k = 0; k < kRuleCoefficientCount; ++k) coeffs[std::string(kRuleCoefficientNames[k])] = r.coefficients[k];
  j["coefficients"] = coeffs;
  j["effort"] = settings.synthesis.fitEffort ? nlohmann::json(r.effort) : nlohmann::json(nullptr);
  j["expression"] = settings.expression.enabled;
  j["tempo"] = {{"suggested_playback_rate", r.tempo.playbackRate},
                {"suggested_speed_scale", r.tempo.speedScale},
                {"suggested_step_length_scale", r.tempo.stepLengthScale},
                {"applied", rep.tempo}};
  j["before"] = {{"pad", padJson(before)}, {"display", std::string(nb.label->display)}, {"distance_to_target", padDistance(before, rep.target)}};
  j["after"] = {{"pad", padJson(after)}, {"display", std::string(na.label->display)}, {"distance_to_target", padDistance(after, rep.target)}};
  j["ik"] = {{"max_miss_m", r.maxIkResidual},           {"mean_miss_m", r.meanIkResidual},
             {"hinge_violations", r.hingeViolations},   {"mean_spine_iterations", r.meanIkIterations},
             {"frames_hands_kept_out", r.handsKeptOut}, {"frames_turns_limited", r.turnsLimited}};
  j["timings"] = {{"restyle_ms", rep.restyleMs}, {"frames", r.clip.frameCount}};
  std::printf("%s\n", j.dump(1).c_str());
}

void printEditText(const EditReport& rep) {
  const RestyleResult& r = rep.r;
  const Pad& target = rep.target;
  const Pad before = r.before, after = r.after;
  const NearestLabel nb = nearestEmotionLabel(before), na = nearestEmotionLabel(after);
  std::printf("target:       %+.2f %+.2f %+.2f%s%s\n", target.p, target.a, target.d, rep.targetName.empty() ? "" : "  ", rep.targetName.c_str());
  std::printf("coefficients:");
  for (double c : r.coefficients) std::printf(" %.3f", c);
  if (rep.settings.synthesis.fitEffort)
    std::printf("  effort %.3f", r.effort);
  else
    std::printf("  effort off");
  std::printf("\nbefore:       %+.3f %+.3f %+.3f  %s, distance to target %.3f\n", before.p, before.a, before.d,
              std::string(nb.label->display).c_str(), padDistance(before, target));
  std::printf("after:        %+.3f %+.3f %+.3f  %s, distance to target %.3f\n", after.p, after.a, after.d, std::string(na.label->display).c_str(),
              padDistance(after, target));
  std::printf(
      "IK:           targets missed by %.4f m at most, %.4f m on average; hands kept out of the body on %d frames, "
      "turns limited on %d; hinge violations %d\n",
      r.maxIkResidual, r.meanIkResidual, r.handsKeptOut, r.turnsLimited, r.hingeViolations);
  std::printf("tempo:        suggested playback x%.2f, speed x%.2f, step length x%.2f (%s)\n", r.tempo.playbackRate, r.tempo.speedScale,
              r.tempo.stepLengthScale, rep.tempo ? "applied: steps scaled, then retimed" : "not applied; --tempo on");
  std::printf("timing:       restyled in %.1f ms (%d frames, both passes and the synthesis; bench/ measures each part)\nwrote %s\n", rep.restyleMs,
              r.clip.frameCount, rep.output.c_str());
}
}  // namespace

static int runEdit(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kEditCommand);
  if (!args.error.empty()) return usageError(args.error);
  if (args.positional.size() != 1) return usageError("edit takes exactly one input BVH file");
  const auto out = args.get("-o");
  const TargetRequest request = parseTargetRequest(args);
  if (request.exitCode) return *request.exitCode;
  const Pad target = *request.pad;
  ControllerSettings settings;
  args.number("--intensity", settings.intensity);
  BvhReadOptions readOptions;
  if (auto e = parseBvhReadOptions(args, readOptions); !e.empty()) return usageError(e);
  parseGeneratorOption(args, settings.synthesis.generator);
  args.onOff("--effort", settings.synthesis.fitEffort);
  args.onOff("--expression", settings.expression.enabled);
  args.number("--kernel-width", settings.expression.kernelWidth);
  bool tempo = false;
  args.onOff("--tempo", tempo);

  auto bundle = eemc::loadModelBundle(modelBundlePath(args.get("--models")));
  if (!bundle) return fail(bundle.error());
  const std::string& in = args.positional[0];
  auto clip = readBvhFile(in, readOptions);
  if (!clip) return fail(clip.error());
  // The clip classify would read, or the reason it would not: the same checks, the same messages.
  if (auto keyframes = analysedKeyframes(*clip, in); !keyframes) return fail(keyframes.error());
  // restyleClip keeps every keyframe of the clip for the fit (duration x 6 + 2): at most an hour's.
  if (static_cast<long long>(clip->duration() * 6.0) + 2 > kMaxBaselineKeyframes) {
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.1f", clip->duration());
    return fail(makeError(ErrorCode::kInvalidArgument,
                          in + ": the clip lasts " + seconds + " s; edit restyles at most an hour of motion at a time (cut the clip into parts)"));
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto models = std::make_shared<const ModelBundle>(std::move(bundle).value());
  auto restyled = restyleClip(*clip, models, target, settings);
  if (!restyled) return fail(Error{restyled.error().code, in + ": " + restyled.error().message});
  const double restyleMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (tempo)
    if (Status st = applySuggestedTempo(*restyled, *models, *out); !st) return fail(st.error());
  if (!isFiniteReading(restyled->before) || !isFiniteReading(restyled->after))  // before anything is written
    return fail(makeError(ErrorCode::kValidationError,
                          in + ": the models read the clip as a non-finite PAD (a damaged model file? " + models->sourcePath() + ")"));
  if (auto st = writeOutputBvh(*out, restyled->clip); !st) return fail(st.error());
  const EditReport report{in, *out, target, request.name, settings, tempo, restyleMs, *restyled};
  if (args.has("--json"))
    printEditJson(report);
  else
    printEditText(report);
  return 0;
}

extern const Command kEditCommand{"edit", "IN.bvh", "restyle a clip toward an emotion", kOptions, true, runEdit};

}  // namespace eemc::cli
