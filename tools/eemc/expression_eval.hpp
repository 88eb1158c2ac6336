#pragma once
// The expression section of `eemc evaluate-edits`: each neutral walk restyled toward each test emotion,
// its posture and tempo cues scored against the same dataset's actor takes of that emotion
// (include/eemc/expression_cues.hpp), leave-take-out: the layer used for a take was learned without it.
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include <eemc/clip_restyler.hpp>
#include <eemc/expression_cues.hpp>

#include "expression_data.hpp"

namespace eemc::cli {

struct EmotionActors {
  const char* emotion;
  std::array<const char*, 2> styles;  // per dataset (1, 2); null when that dataset has none
};
inline constexpr std::array<EmotionActors, 6> kEmotionActors = {{
    {"Sad", {"1-sad", nullptr}},
    {"Confident", {"1-giant", "2-masculine"}},
    {"Tired", {"1-tired", "2-exhausted"}},
    {"Afraid", {"1-not-confident", nullptr}},
    {"Angry", {"1-angry", nullptr}},
    {"Happy", {"1-happy", "2-youthful"}},
}};

struct ExpressionEvalOptions {
  int takesPerStyle = 3;  // held-out actor takes per style and dataset (dataset-1 has 2)
  bool labelTargets = false;  // target each actor style's own label PAD instead of the emotion's preset
};

inline Result<std::string> evaluateExpression(const Args& args, const std::shared_ptr<const ModelBundle>& models, ControllerSettings settings,
                                              ExpressionEvalOptions options = {}) {
  std::vector<std::string> notes;
  auto loaded = loadLabelledWalks(args, notes);
  if (!loaded) return loaded.error();
  const std::vector<LabelledWalk>& walks = *loaded;
  std::map<std::string, ExpressionCues> cues;
  for (const auto& w : walks) {
    auto c = measureExpressionCues(w.clip);
    if (!c) return Error{c.error().code, w.path + ": " + c.error().message};
    cues[w.stem] = *c;
  }
  auto meanCues = [&](const std::vector<const LabelledWalk*>& of) {
    ExpressionCues m{};
    for (const auto* w : of)
      for (std::size_t i = 0; i < kExpressionCueCount; ++i) m[i] += cues[w->stem][i] / static_cast<double>(of.size());
    return m;
  };
  std::ostringstream md;
  char buf[512];
  md << "\n## Expression: the edit beside the actors' own walks\n\n"
        "Each neutral walk of a dataset is restyled toward each test emotion and compared with that dataset's actor takes of\n"
        "the emotion (dataset 1: one actor per style, two takes; dataset 2: up to "
     << options.takesPerStyle
     << " takes per style held out in turn). Scores are gap closures\n"
        "(include/eemc/expression_cues.hpp): per cue 1 - |edit - actor| / |input - actor| over the cues where the actor differs\n"
        "noticeably from the input, then the mean; 1 = lands on the actor, 0 = no change. The layer used for a take was\n"
        "learned without that take. *Ceiling*: the input plus the training takes' mean change (style minus neutral), scored\n"
        "the same way: takes of one style differ, so this is what an edit can expect on a take it never saw. *Tempo*: the\n"
        "controller's suggested cadence, speed and step length (the input's times the suggested ratios) scored the same way.\n\n"
        "| emotion | actor style | pairs | posture: rules only | rules + layer | ceiling | tempo: suggested | ceiling |\n"
        "|---|---|---|---|---|---|---|---|\n";
  std::map<std::string, std::array<double, kExpressionCueCount>> perCueSum;
  std::map<std::string, std::array<int, kExpressionCueCount>> perCueCount;
  double layerSum = 0.0, rulesSum = 0.0, ceilSum = 0.0;
  int rowsCount = 0;
  for (const EmotionActors& ea : kEmotionActors) {
    for (int ds = 1; ds <= 2; ++ds) {
      const char* style = ea.styles[static_cast<std::size_t>(ds - 1)];
      if (!style) continue;
      EmotionPreset preset = *findEmotionPreset(ea.emotion);
      if (options.labelTargets) preset.pad = kEmotionLabels[*labelOfStyle(style)].pad;
      const std::size_t neutral = *emotionLabelIndex("neutral");
      std::vector<const LabelledWalk*> neutrals, takes;
      for (const auto& w : walks) {
        if (w.name.dataset != ds) continue;
        if (w.label == neutral) neutrals.push_back(&w);
        if (w.name.style == style) takes.push_back(&w);
      }
      if (neutrals.empty() || takes.empty()) continue;
      if (static_cast<int>(takes.size()) > options.takesPerStyle) takes.resize(static_cast<std::size_t>(options.takesPerStyle));
      double sumRules = 0, sumLayer = 0, sumCeil = 0, sumTempo = 0, sumTempoCeil = 0;
      int pairs = 0;
      for (const LabelledWalk* take : takes) {
        // The layer without this take.
        auto layer = learnExpressionLayer(statsOf(walks, take->stem));
        if (!layer) return layer.error();
        auto fold = std::make_shared<ModelBundle>(*models);
        fold->setExpressionLayer(*layer);
        const std::shared_ptr<const ModelBundle> foldModels = fold;
        std::vector<const LabelledWalk*> trainTakes;
        for (const auto& w : walks)
          if (w.name.dataset == ds && w.name.style == style && w.stem != take->stem) trainTakes.push_back(&w);
        const ExpressionCues change = [&] {
          ExpressionCues a = meanCues(trainTakes), b = meanCues(neutrals), d{};
          for (std::size_t i = 0; i < kExpressionCueCount; ++i) d[i] = a[i] - b[i];
          return d;
        }();
        const ExpressionCues& actor = cues[take->stem];
        for (const LabelledWalk* input : neutrals) {
          const ExpressionCues& in = cues[input->stem];
          ExpressionCues ceiling{};
          for (std::size_t i = 0; i < kExpressionCueCount; ++i) ceiling[i] = in[i] + change[i];
          ControllerSettings rulesOnly = settings, withLayer = settings;
          rulesOnly.expression = false;
          withLayer.expression = true;
          auto a = restyleClip(input->clip, foldModels, preset.pad, rulesOnly);
          if (!a) return Error{a.error().code, input->path + ": " + a.error().message};
          auto b = restyleClip(input->clip, foldModels, preset.pad, withLayer);
          if (!b) return Error{b.error().code, input->path + ": " + b.error().message};
          auto ca = measureExpressionCues(a->clip), cb = measureExpressionCues(b->clip);
          if (!ca || !cb) return Error{ErrorCode::kValidationError, input->path + ": cues of the edit could not be measured"};
          const GapClosure gr = gapClosure(in, *ca, actor, 0, kPostureCueCount), gl = gapClosure(in, *cb, actor, 0, kPostureCueCount),
                           gc = gapClosure(in, ceiling, actor, 0, kPostureCueCount);
          // Tempo as the controller suggests it.
          ExpressionCues tempo = in;
          ExpressionMix mix;
          layer->addTo(mix, preset.pad, 1.0);
          const TempoSuggestion t = layer->tempo(mix);
          tempo[static_cast<std::size_t>(ExpressionCue::kSpeed)] *= t.speedScale;
          tempo[static_cast<std::size_t>(ExpressionCue::kCadence)] *= t.playbackRate;
          tempo[static_cast<std::size_t>(ExpressionCue::kStepLength)] *= t.stepLengthScale;
          const GapClosure gt = gapClosure(in, tempo, actor, kPostureCueCount, kExpressionCueCount),
                           gtc = gapClosure(in, ceiling, actor, kPostureCueCount, kExpressionCueCount);
          sumRules += gr.mean;
          sumLayer += gl.mean;
          sumCeil += gc.mean;
          sumTempo += gt.mean;
          sumTempoCeil += gtc.mean;
          ++pairs;
          auto& s = perCueSum[ea.emotion];
          auto& n = perCueCount[ea.emotion];
          for (std::size_t i = 0; i < kPostureCueCount; ++i)
            if (!std::isnan(gl.perCue[i])) { s[i] += gl.perCue[i]; ++n[i]; }
        }
      }
      if (pairs == 0) continue;
      const double p = pairs;
      std::snprintf(buf, sizeof buf, "| %s | %s | %d | %+.2f | %+.2f | %+.2f | %+.2f | %+.2f |\n", ea.emotion, style, pairs, sumRules / p,
                    sumLayer / p, sumCeil / p, sumTempo / p, sumTempoCeil / p);
      md << buf;
      rulesSum += sumRules / p;
      layerSum += sumLayer / p;
      ceilSum += sumCeil / p;
      ++rowsCount;
    }
  }
  if (rowsCount > 0) {
    std::snprintf(buf, sizeof buf, "\nMean over the %d rows: posture rules only **%+.2f**, rules + layer **%+.2f**, ceiling **%+.2f**.\n", rowsCount,
                  rulesSum / rowsCount, layerSum / rowsCount, ceilSum / rowsCount);
    md << buf;
  }
  md << "\nPer cue, rules + layer (mean closure over the pairs where the cue counts; blank: it never did):\n\n| emotion |";
  for (std::size_t i = 0; i < kPostureCueCount; ++i) md << " " << kExpressionCues[i].name << " |";
  md << "\n|---|";
  for (std::size_t i = 0; i < kPostureCueCount; ++i) md << "---|";
  md << "\n";
  for (const EmotionActors& ea : kEmotionActors) {
    md << "| " << ea.emotion << " |";
    for (std::size_t i = 0; i < kPostureCueCount; ++i) {
      const int n = perCueCount[ea.emotion][i];
      if (n == 0) { md << " |"; continue; }
      std::snprintf(buf, sizeof buf, " %+.2f |", perCueSum[ea.emotion][i] / n);
      md << buf;
    }
    md << "\n";
  }
  for (const auto& n : notes) md << "\n* " << n;
  md << "\n";
  return md.str();
}

}  // namespace eemc::cli
