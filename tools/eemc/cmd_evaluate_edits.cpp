// eemc evaluate-edits [--data DIR] [--models DIR] [--generator ae|direct] [--effort on|off] [--ik-stall X] [--ik-iterations N] [-o OUT.md]: the closed loop
// of issue 6. Every neutral walk is restyled toward the six test emotions; the classifier's
// clip-final PAD before and after is compared with the target, and motion quality is measured.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include <eemc/bvh.hpp>
#include <eemc/clip_restyler.hpp>
#include <eemc/emotion_labels.hpp>
#include <eemc/motion_quality.hpp>

#include "cli_util.hpp"
#include "commands.hpp"

namespace eemc::cli {

namespace {

struct Row {
  double before = 0, after = 0;
  int closer = 0, hits = 0, clips = 0;
  double skatingBase = 0, skatingEdit = 0, rootDeviation = 0, ikMean = 0, ikMax = 0, effort = 0;
  int hingeViolations = 0;
};


Result<std::string> evaluateMode(const std::vector<std::string>& walks, const std::shared_ptr<const ModelBundle>& models,
                                 const ControllerSettings& settings) {
  std::map<std::string, Row> rows;
  for (const std::string& path : walks) {
    auto clip = readBvhFile(path);
    if (!clip) return clip.error();
    auto base = roleTrackOf(*clip);
    if (!base) return Error{base.error().code, path + ": " + base.error().message};
    const double skatingBase = footSkating(*base);
    for (const char* name : kTestEmotions) {
      const EmotionPreset preset = *findEmotionPreset(name);
      auto r = restyleClip(*clip, models, preset.pad, settings);
      if (!r) return Error{r.error().code, path + ": " + r.error().message};
      auto edited = roleTrackOf(r->clip);
      if (!edited) return edited.error();
      Row& row = rows[name];
      const double db = padDistance(r->before, preset.pad), da = padDistance(r->after, preset.pad);
      row.before += db;
      row.after += da;
      row.closer += da < db;
      // A hit: the nearest label of the edited clip has the preset's display name (Tired covers
      // both tired labels; Exhausted is the same preset).
      const std::string_view display = nearestEmotionLabel(r->after).label->display;
      row.hits += display == preset.name || (std::string_view(name) == "Tired" && display == "Exhausted");
      ++row.clips;
      row.skatingBase += skatingBase;
      row.skatingEdit += footSkating(*edited);
      row.rootDeviation = std::max(row.rootDeviation, maxRootPathDeviation(*base, *edited));
      row.effort += r->effort;
      row.ikMean += r->meanIkResidual;
      row.ikMax = std::max(row.ikMax, r->maxIkResidual);
      row.hingeViolations += r->hingeViolations;
    }
  }

  std::ostringstream md;
  md << "\n## Generator: " << (settings.generator == GeneratorMode::kDirect ? "direct" : "autoencoder")
     << (settings.effort ? ", with the effort extension" : ", posture rules only (no effort)");
  if (settings.ik.stallTolerance > 0.0) md << ", IK stall tolerance " << settings.ik.stallTolerance;
  if (settings.ik.maxIterations != FullBodyIkSettings{}.maxIterations) md << ", at most " << settings.ik.maxIterations << " IK iterations";
  md << "\n\n"
        "| emotion | mean distance before | after | reduction | closer | nearest-label hits | mean effort | skating edit/base | root path max | IK residual mean / max | hinge violations |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n";
  double reductionSum = 0.0;
  int emotionsCloser = 0;
  char buf[512];
  for (const char* name : kTestEmotions) {
    const Row& r = rows[name];
    const double before = r.before / r.clips, after = r.after / r.clips, reduction = 1.0 - after / before;
    reductionSum += reduction;
    emotionsCloser += after < before;
    std::snprintf(buf, sizeof buf, "| %s | %.3f | %.3f | %+.0f %% | %d/%d | %d/%d | %.2f | %.2f | %.4f m | %.3f / %.3f m | %d |\n", name, before,
                  after, 100.0 * reduction, r.closer, r.clips, r.hits, r.clips, r.effort / r.clips, r.skatingEdit / std::max(1e-9, r.skatingBase), r.rootDeviation,
                  r.ikMean / r.clips, r.ikMax, r.hingeViolations);
    md << buf;
  }
  std::snprintf(buf, sizeof buf, "\nMean distance reduction over the six emotions: **%+.0f %%**; emotions whose mean distance fell: **%d of 6**.\n",
                100.0 * reductionSum / 6.0, emotionsCloser);
  md << buf;
  return md.str();
}

}  // namespace

int runEvaluateEdits(int argc, char** argv) {
  Args args = parseArgs(argc, argv, {"--data", "--models", "--generator", "--effort", "--ik-stall", "--ik-iterations", "-o"}, {});
  if (!args.error.empty()) return usageError(args.error);
  ControllerSettings settings;
  if (!parseGeneratorOption(args, settings.generator)) return usageError("--generator must be ae or direct");
  if (!parseEffortOption(args, settings.effort)) return usageError("--effort must be on or off");
  if (!parseIkStallOption(args, settings.ik)) return usageError("--ik-stall must be a number in [0, 1)");
  if (!parseIkIterationsOption(args, settings.ik)) return usageError("--ik-iterations must be an integer in [1, 100]");
  auto loaded = loadSharedModels(args);
  if (!loaded) return fail(loaded.error());
  const std::shared_ptr<const ModelBundle> models = std::move(loaded).value();

  auto found = findNeutralWalks(args);
  if (!found) return fail(found.error());
  std::vector<std::string> walks = std::move(found).value();

  std::ostringstream md;
  md << "# Closed-loop evaluation of the edit\n\nWritten by `eemc evaluate-edits` (models: " << pathForDocs(models->manifestPath())
     << "). Every neutral walk in the data (" << walks.size()
     << " clips) is restyled toward each test emotion with `restyleClip` (the `eemc edit` path); the distance is between the\n"
        "classifier's clip-final PAD and the target preset. A nearest-label hit means the edited clip's closest label has the\n"
        "preset's display name. Foot skating is the mean horizontal ankle speed during ground contact (edited / baseline). The\n"
        "root path is the largest horizontal pelvis deviation from the baseline. \"Posture rules only\" is SPEC §7; \"with the\n"
        "effort extension\" also scales arm, neck and pelvis-bob oscillation by a coefficient fitted on the wrist and neck\n"
        "accelerations (include/eemc/effort_extension.hpp; its mean per emotion is listed). What these numbers mean, and what\n"
        "they do not: docs/evaluation-notes.md.\n";
  // Every combination of generator and effort unless the options pin them.
  std::vector<GeneratorMode> generators = {GeneratorMode::kDirect, GeneratorMode::kAutoencoder};
  if (args.get("--generator")) generators = {settings.generator};
  std::vector<bool> efforts = {true, false};
  if (args.get("--effort")) efforts = {settings.effort};
  for (GeneratorMode mode : generators)
    for (bool effort : efforts) {
    settings.generator = mode;
    settings.effort = effort;
    auto section = evaluateMode(walks, models, settings);
    if (!section) return fail(section.error());
    md << *section;
    }
  if (auto out = args.get("-o")) {
    if (auto st = writeFileAtomically(*out, md.str()); !st) return fail(st.error());
    std::printf("wrote %s\n", out->c_str());
  }
  std::printf("%s", md.str().c_str());
  return 0;
}

}  // namespace eemc::cli
