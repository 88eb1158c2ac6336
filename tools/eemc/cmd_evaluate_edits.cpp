// eemc evaluate-edits: every neutral walk restyled toward the
// six test emotions; per emotion, the classifier's closed loop and the motion's artifacts against its input.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include <eemc/bvh/bvh.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/offline/clip_classification.hpp>
#include <eemc/offline/clip_restyler.hpp>
#include <eemc/offline/motion_quality.hpp>

#include "cli_output.hpp"
#include "cli_util.hpp"
#include "commands.hpp"
#include "expression_eval.hpp"
#include "legibility_eval.hpp"

namespace eemc::cli {

namespace {
constexpr Option kOptions[] = {
    kDataOption,
    kModelsOption,
    kGeneratorOption,
    kEffortOption,
    kExpressionOption,
    {"--only", "", "one part of the report", OptionKind::kChoice, 0, 0, "closed-loop|expression|legibility"},
    {"--recogniser", "FILE", "the gait recogniser that judges legibility (default: recogniser.json beside the models)"},
    {"--rules-with-expression", "X", "the rules' share with the layer on", OptionKind::kNumber, 0.0, 1.0},
    {"--effort-with-expression", "X", "the effort extension's share with the layer on", OptionKind::kNumber, 0.0, 1.0},
    {"--rules-reach-back", "X", "how far the rules may straighten an arm the layer bends, toward the input's reach", OptionKind::kNumber, 0.0, 1.0},
    {"--expression-target", "", "score toward the presets or each actor style's label PAD", OptionKind::kChoice, 0, 0, "preset|label"},
    {"--kernel-width", "W", "the expression layer's kernel over the label table, PAD units (default: the layer's own)", OptionKind::kNumber,
     ExpressionLayer::kMinKernelWidth, ExpressionLayer::kMaxKernelWidth},
    kTempoOption,
    {"--intensity", "X", "how much of each edit is applied", OptionKind::kNumber, 0.0, 1.0},
    {"-o", "OUT.md", "also write the report there"}};
}  // namespace

namespace {

// The kernel width that separates the labels of one emotion from different actors (tired and tired_2
// are 0.07 apart in PAD): a label's own PAD gets 94 % of the weight against that neighbour.
constexpr double kStyleKernelWidth = 0.03;

struct Row {
  double before = 0, after = 0;
  int closer = 0, hits = 0, clips = 0;
  double ikMean = 0, ikMax = 0, effort = 0;
  int hingeViolations = 0;
  // Artifacts, summed over clips (fractions and speeds) or the worst clip (angles, lengths).
  double handsIn = 0, handsInInput = 0, belowGround = 0, belowGroundInput = 0, slide = 0, slideInput = 0;
  double maxTurn = 0, maxTurnInput = 0, turnExcess = 0, rootPath = 0, boneStretch = 0;
  int reversedKnees = 0, reversedElbows = 0;
  double offHingeKnees = 0, offHingeElbows = 0, offHingeKneesInput = 0, offHingeElbowsInput = 0;
};

std::string configurationTitle(const ControllerSettings& s, bool tempo) {
  return std::string(s.expression.enabled ? "expression layer + rules" : "rules only") + ", generator " +
         (s.synthesis.generator == GeneratorMode::kDirect ? "direct" : "autoencoder") +
         (s.synthesis.fitEffort ? ", effort extension on" : ", no effort extension") +
         (tempo ? ", suggested tempo applied (the closed loop reads the retimed clip; the artifacts are the edit's before retiming)" : "");
}

// What every section of the report reads.
struct EditEvaluation {
  std::shared_ptr<const ModelBundle> models;
  std::vector<std::string> walks;
  BvhReadOptions readOptions;
};

// One restyled clip added to its emotion's row: the closed loop's distances and the edit's artifacts.
void addToRow(Row& row, const char* name, const EmotionPreset& preset, const RestyleResult& r, const ArtifactMeasures& m) {
  const double db = padDistance(r.before, preset.pad), da = padDistance(r.after, preset.pad);
  row.before += db;
  row.after += da;
  row.closer += da < db;
  // A hit: the nearest label of the edited clip has the preset's display name (Tired covers
  // both tired labels; Exhausted is the same preset).
  const std::string_view display = nearestEmotionLabel(r.after).label->display;
  row.hits += display == preset.name || (std::string_view(name) == "Tired" && display == "Exhausted");
  ++row.clips;
  row.effort += r.effort;
  row.ikMean += r.meanIkResidual;
  row.ikMax = std::max(row.ikMax, r.maxIkResidual);
  row.hingeViolations += r.hingeViolations;
  row.handsIn += m.handsInBody;
  row.handsInInput += m.handsInBodyInput;
  row.belowGround += m.feetBelowGround;
  row.belowGroundInput += m.feetBelowGroundInput;
  row.slide += m.footSlide;
  row.slideInput += m.footSlideInput;
  row.maxTurn = std::max(row.maxTurn, m.maxTurn);
  row.maxTurnInput = std::max(row.maxTurnInput, m.maxTurnInput);
  row.turnExcess = std::max(row.turnExcess, m.maxTurnExcess);
  row.rootPath = std::max(row.rootPath, m.rootPath);
  row.boneStretch = std::max(row.boneStretch, m.boneStretch);
  row.reversedKnees += m.reversedKnees;
  row.reversedElbows += m.reversedElbows;
  row.offHingeKnees += m.offHingeKnees;
  row.offHingeElbows += m.offHingeElbows;
  row.offHingeKneesInput += m.offHingeKneesInput;
  row.offHingeElbowsInput += m.offHingeElbowsInput;
}

// One walk restyled toward every test emotion, each edit added to its emotion's row.
Status evaluateWalk(const EditEvaluation& e, const std::string& path, const ControllerSettings& settings, bool tempo,
                    std::map<std::string, Row>& rows) {
  auto clip = readBvhFile(path, e.readOptions);
  if (!clip) return clip.error();
  for (const char* name : kTestEmotions) {
    const EmotionPreset preset = *findEmotionPreset(name);
    auto r = restyleClip(*clip, e.models, preset.pad, settings);
    if (!r) return Error{r.error().code, path + ": " + r.error().message};
    auto m = measureArtifacts(*clip, r->clip);
    if (!m) return Error{m.error().code, path + ": " + m.error().message};
    if (tempo) {  // the closed loop reads the retimed edit
      auto retimed = applyTempo(r->clip, r->tempo);
      if (!retimed) return Error{retimed.error().code, path + ": " + retimed.error().message};
      auto pad = classifyClipFinal(*retimed, *e.models);
      if (!pad) return Error{pad.error().code, path + ": " + pad.error().message};
      r->after = *pad;
    }
    addToRow(rows[name], name, preset, *r, *m);
  }
  return {};
}

void appendClosedLoopTable(std::ostringstream& md, std::map<std::string, Row>& rows) {
  md << "\n\n### Closed loop (our classifier)\n\n"
        "| emotion | mean distance before | after | reduction | closer | nearest-label hits | mean effort | IK miss mean / max | hinge violations |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  double reductionSum = 0.0;
  int emotionsCloser = 0;
  char buf[512];
  for (const char* name : kTestEmotions) {
    const Row& r = rows[name];
    const double before = r.before / r.clips, after = r.after / r.clips, reduction = 1.0 - after / before;
    reductionSum += reduction;
    emotionsCloser += after < before;
    std::snprintf(buf, sizeof buf, "| %s | %.3f | %.3f | %+.1f %% | %d/%d | %d/%d | %.2f | %.3f / %.3f m | %d |\n", name, before, after,
                  100.0 * reduction, r.closer, r.clips, r.hits, r.clips, r.effort / r.clips, r.ikMean / r.clips, r.ikMax, r.hingeViolations);
    md << buf;
  }
  std::snprintf(buf, sizeof buf, "\nMean distance reduction over the six emotions: **%+.1f %%**; emotions whose mean distance fell: **%d of 6**.\n",
                100.0 * reductionSum / 6.0, emotionsCloser);
  md << buf;
}

void appendArtifactTable(std::ostringstream& md, std::map<std::string, Row>& rows) {
  md << "\n### Artifacts (edit against its input)\n\n"
        "| emotion | hands in body: edit / input | largest turn in a frame: edit / input | worst joint's excess | reversed knees / elbows | "
        "off-hinge knees: edit / input | off-hinge elbows: edit / input | "
        "foot slide: edit / input | feet below ground: edit / input | root path max | bone stretch max |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n";
  char buf[512];
  for (const char* name : kTestEmotions) {
    const Row& r = rows[name];
    const double n = r.clips;
    std::snprintf(buf, sizeof buf,
                  "| %s | %.1f %% / %.1f %% | %.1f° / %.1f° | %+.1f° | %d / %d | %.1f %% / %.1f %% | %.1f %% / %.1f %% | %.3f / %.3f m/s | "
                  "%.1f %% / %.1f %% | %.4f m | %.4f m |\n",
                  name, 100.0 * r.handsIn / n, 100.0 * r.handsInInput / n, r.maxTurn, r.maxTurnInput, r.turnExcess, r.reversedKnees, r.reversedElbows,
                  100.0 * r.offHingeKnees / n, 100.0 * r.offHingeKneesInput / n, 100.0 * r.offHingeElbows / n, 100.0 * r.offHingeElbowsInput / n,
                  r.slide / n, r.slideInput / n, 100.0 * r.belowGround / n, 100.0 * r.belowGroundInput / n, r.rootPath, r.boneStretch);
    md << buf;
  }
}

Result<std::string> evaluateConfiguration(const EditEvaluation& e, const ControllerSettings& settings, bool tempo) {
  std::map<std::string, Row> rows;
  for (const std::string& path : e.walks)
    if (Status st = evaluateWalk(e, path, settings, tempo, rows); !st) return st.error();
  std::ostringstream md;
  md << "\n## " << configurationTitle(settings, tempo);
  appendClosedLoopTable(md, rows);
  appendArtifactTable(md, rows);
  return md.str();
}

// The options' generator, effort, shares, reach bound, kernel width and intensity.
ControllerSettings settingsOf(const Args& args) {
  ControllerSettings settings;
  parseGeneratorOption(args, settings.synthesis.generator);
  args.onOff("--effort", settings.synthesis.fitEffort);
  args.number("--rules-with-expression", settings.expression.rulesShare);
  args.number("--effort-with-expression", settings.expression.effortShare);
  args.number("--rules-reach-back", settings.expression.rulesReachBack);
  args.number("--kernel-width", settings.expression.kernelWidth);
  args.number("--intensity", settings.intensity);
  return settings;
}

// The shipped settings but the shares, the reach bound, the kernel width and the intensity the options give.
ControllerSettings shippedSettings(const ControllerSettings& settings) {
  ControllerSettings s;
  s.expression.rulesShare = settings.expression.rulesShare;
  s.expression.effortShare = settings.expression.effortShare;
  s.expression.rulesReachBack = settings.expression.rulesReachBack;
  s.expression.kernelWidth = settings.expression.kernelWidth;
  s.intensity = settings.intensity;
  return s;
}

void appendIntroduction(std::ostringstream& md, const EditEvaluation& e) {
  md << "# Evaluation of the edit\n\nWritten by `eemc evaluate-edits` (models: " << pathForDocs(e.models->sourcePath())
     << "). Every neutral walk in the data (" << e.walks.size()
     << " clips) is restyled toward each test emotion with `restyleClip` (the `eemc edit` path).\n\n"
        "*Closed loop*: the distance between our classifier's clip-final PAD and the target preset, before and after; a\n"
        "nearest-label hit means the edited clip's closest label has the preset's display name. Our classifier is a proxy,\n"
        "not the judge (docs/evaluation-notes.md). *IK miss*: how far the IK left its targets (out of reach, or softened near\n"
        "full extension).\n\n"
        "*Artifacts* (include/eemc/offline/motion_quality.hpp), each against the same clip unedited: frames with a wrist inside the\n"
        "torso's or the thighs' keep-out volume and deeper than the input's; the largest one-frame change of any joint's\n"
        "local rotation, and the largest excess of one joint's over its own in the input; knee or elbow frames bent the\n"
        "other way from the input's bend; knee or elbow frames bent in a plane more than 45° off the limb's hinge (the\n"
        "input's mean bend axis in the upper segment's frame); mean horizontal ankle speed in ground contact; frames with a foot point more\n"
        "than 1 cm below the input's ground; the largest horizontal pelvis deviation and change of a bone's length.\n"
        "Fractions and speeds are means over clips; angles and lengths are the worst clip.\n";
}

// Every combination of layer, generator and effort unless the options pin them; `settings` is left at
// the last combination.
Status appendClosedLoopSections(std::ostringstream& md, const Args& args, const EditEvaluation& e, ControllerSettings& settings, bool tempo) {
  std::vector<bool> expressions = {true, false};
  if (args.get("--expression")) expressions = {settings.expression.enabled};
  std::vector<GeneratorMode> generators = {GeneratorMode::kDirect, GeneratorMode::kAutoencoder};
  if (args.get("--generator")) generators = {settings.synthesis.generator};
  std::vector<bool> efforts = {true, false};
  if (args.get("--effort")) efforts = {settings.synthesis.fitEffort};
  for (bool expression : expressions)
    for (GeneratorMode mode : generators)
      for (bool effort : efforts) {
        settings.synthesis.generator = mode;
        settings.synthesis.fitEffort = effort;
        settings.expression.enabled = expression;
        auto section = evaluateConfiguration(e, settings, tempo);
        if (!section) return section.error();
        md << *section;
      }
  return {};
}

// The expression scores toward the presets (or the labels) and, unless --expression-target pins one,
// again with each actor style addressed on its own.
Status appendExpressionSections(std::ostringstream& md, const Args& args, const EditEvaluation& e, const ControllerSettings& settings) {
  ControllerSettings defaults = shippedSettings(settings);
  if (args.get("--generator")) defaults.synthesis.generator = settings.synthesis.generator;
  if (args.get("--effort")) defaults.synthesis.fitEffort = settings.synthesis.fitEffort;
  ExpressionEvalOptions eo;
  if (auto t = args.get("--expression-target")) {
    eo.labelTargets = *t == "label";
  }
  auto data = loadExpressionData(args);  // read once for both sections
  if (!data) return data.error();
  auto section = evaluateExpression(*data, e.models, defaults, eo);
  if (!section) return section.error();
  md << *section;
  if (args.get("--expression-target")) return {};
  // A label's PAD, a kernel narrow enough that labels of one emotion from different actors do not blend.
  ExpressionEvalOptions styles = eo;
  styles.labelTargets = true;
  styles.fullSection = false;
  ControllerSettings narrow = defaults;
  if (!args.get("--kernel-width")) narrow.expression.kernelWidth = kStyleKernelWidth;
  char heading[256];
  std::snprintf(heading, sizeof heading, "Toward each actor style's own label PAD, kernel width %.2f (`ControllerSettings::expression.kernelWidth`)",
                narrow.expression.kernelWidth > 0.0 ? narrow.expression.kernelWidth : e.models->expressionLayer().kernelWidth());
  styles.heading = heading;
  auto second = evaluateExpression(*data, e.models, narrow, styles);
  if (!second) return second.error();
  md << *second;
  return {};
}

}  // namespace

static int runEvaluateEdits(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kEvaluateEditsCommand);
  if (!args.error.empty()) return usageError(args.error);
  ControllerSettings settings = settingsOf(args);
  EditEvaluation e;
  if (auto err = parseBvhReadOptions(args, e.readOptions); !err.empty()) return usageError(err);
  auto loaded = loadSharedModels(args);
  if (!loaded) return fail(loaded.error());
  e.models = std::move(loaded).value();
  args.onOff("--expression", settings.expression.enabled);
  bool tempo = false;
  args.onOff("--tempo", tempo);
  const auto only = args.get("--only");
  auto found = findNeutralWalks(args);
  if (!found) return fail(found.error());
  e.walks = std::move(found).value();

  std::ostringstream md;
  appendIntroduction(md, e);
  if (settings.intensity != 1.0) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "\nEvery edit here is at intensity %.2f (`ControllerSettings::intensity`; 1 is the actors' own change).\n",
                  settings.intensity);
    md << buf;
  }
  if (!only || *only == "legibility") {
    auto section = evaluateLegibility(args, e.models, shippedSettings(settings), e.readOptions);
    if (!section) return fail(section.error());
    md << *section;
  }
  if (!only || *only == "closed-loop")
    if (Status st = appendClosedLoopSections(md, args, e, settings, tempo); !st) return fail(st.error());
  // The full report also reads the shipped configuration with its suggested tempo applied, as a game
  // that follows the controller's playback rate and speed scale shows it (`eemc edit --tempo on`).
  if (!only && !args.get("--tempo") && !args.get("--expression") && !args.get("--generator") && !args.get("--effort")) {
    auto section = evaluateConfiguration(e, shippedSettings(settings), true);
    if (!section) return fail(section.error());
    md << *section;
  }
  if (!only || *only == "expression")
    if (Status st = appendExpressionSections(md, args, e, settings); !st) return fail(st.error());
  if (auto out = args.get("-o")) {
    if (auto st = writeOutputFile(*out, md.str()); !st) return fail(st.error());
    std::printf("wrote %s\n", out->c_str());
  }
  std::printf("%s", md.str().c_str());
  return 0;
}

extern const Command kEvaluateEditsCommand{"evaluate-edits", "",   "closed loop, artifacts and expression scores over every neutral walk",
                                           kOptions,         true, runEvaluateEdits};

}  // namespace eemc::cli
