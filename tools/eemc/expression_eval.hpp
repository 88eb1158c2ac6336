#pragma once
// The expression section of `eemc evaluate-edits`: each neutral walk restyled toward each test emotion,
// its posture and tempo cues scored against the same dataset's actor takes of that emotion
// (include/eemc/offline/expression_cues.hpp), leave-take-out: the layer used for a take was learned without it.
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <span>
#include <sstream>
#include <string_view>
#include <utility>

#include <eemc/offline/clip_restyler.hpp>
#include <eemc/offline/expression_cues.hpp>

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
  int takesPerStyle = 3;      // held-out actor takes per style and dataset (dataset-1 has 2)
  bool labelTargets = false;  // target each actor style's own label PAD instead of the emotion's preset
  // The full section (heading, explanation, every table) or, false, only the scores under `heading`.
  bool fullSection = true;
  std::string heading;
};

// The labelled walks and their cues, read once for every section that scores against them.
struct ExpressionData {
  std::vector<LabelledWalk> walks;
  std::map<std::string, ExpressionCues, std::less<>> cues;  // by stem
  std::vector<std::string> notes;                           // walks left out, and why
};

inline Result<ExpressionData> loadExpressionData(const Args& args) {
  ExpressionData data;
  auto loaded = loadLabelledWalks(args, data.notes);
  if (!loaded) return loaded.error();
  data.walks = std::move(loaded).value();
  for (const auto& w : data.walks) {
    auto c = measureExpressionCues(w.clip);
    if (!c) return Error{c.error().code, w.path + ": " + c.error().message};
    data.cues[w.stem] = *c;
  }
  return data;
}

// The header of a table with a column per posture cue after `leadingColumns` others, whose header
// cells `leading` holds ("| emotion |").
inline void appendCueTableHeader(std::ostringstream& md, std::string_view leading, int leadingColumns) {
  md << leading;
  for (std::size_t i = 0; i < kPostureCueCount; ++i) md << " " << kExpressionCues[i].name << " |";
  md << "\n|";
  for (int c = 0; c < leadingColumns; ++c) md << "---|";
  for (std::size_t i = 0; i < kPostureCueCount; ++i) md << "---|";
  md << "\n";
}
// A row's cells: closures (blank where NaN: the cue never counted), or cue values in their unit.
inline void appendClosureCells(std::ostringstream& md, std::span<const double> closures) {
  char buf[32];
  for (double v : closures) {
    if (std::isnan(v)) {
      md << " |";
      continue;
    }
    std::snprintf(buf, sizeof buf, " %+.2f |", v);
    md << buf;
  }
}
inline void appendCueValueCells(std::ostringstream& md, std::span<const double> values) {
  char buf[32];
  for (std::size_t i = 0; i < kPostureCueCount; ++i) {
    std::snprintf(buf, sizeof buf, kExpressionCues[i].unit == "deg" ? " %+.1f |" : " %+.3f |", values[i]);
    md << buf;
  }
}

inline Result<std::string> evaluateExpression(const ExpressionData& data, const std::shared_ptr<const ModelBundle>& models,
                                              ControllerSettings settings, ExpressionEvalOptions options = {}) {
  const std::vector<LabelledWalk>& walks = data.walks;
  auto meanCues = [&](const std::vector<const LabelledWalk*>& of) {
    ExpressionCues m{};
    for (const auto* w : of)
      for (std::size_t i = 0; i < kExpressionCueCount; ++i) m[i] += data.cues.find(w->stem)->second[i] / static_cast<double>(of.size());
    return m;
  };
  // A dataset's neutral walks and its takes of one style.
  const std::size_t neutral = *emotionLabelIndex("neutral");
  auto walksOf = [&](int dataset, std::string_view style) {
    std::pair<std::vector<const LabelledWalk*>, std::vector<const LabelledWalk*>> found;
    for (const auto& w : walks) {
      if (w.name.dataset != dataset) continue;
      if (w.label == neutral) found.first.push_back(&w);
      if (w.name.style == style) found.second.push_back(&w);
    }
    return found;
  };
  std::ostringstream md;
  char buf[512];
  if (options.fullSection) {
    md << "\n## Expression: the edit beside the actors' own walks\n\n"
          "Each neutral walk of a dataset is restyled toward each test emotion and compared with that dataset's actor takes of\n"
          "the emotion (dataset 1: one actor per style, two takes; dataset 2: up to "
       << options.takesPerStyle
       << " takes per style held out in turn). Scores are gap closures\n"
          "(include/eemc/offline/expression_cues.hpp): per cue 1 - |edit - actor| / |input - actor| over the cues where the actor differs\n"
          "noticeably from the input, then the mean; 1 = lands on the actor, 0 = no change. The layer used for a take was\n"
          "learned without that take. *Ceiling*: the input plus the training takes' mean change (style minus neutral), scored\n"
          "the same way: takes of one style differ, so this is what an edit can expect on a take it never saw. *+ tempo* and\n"
          "*tempo: applied*: the layered edit with the suggested tempo applied as `eemc edit --tempo on` does (steps scaled with\n"
          "the feet planted, then the clip retimed), its posture and its tempo cues (speed, cadence, step length) scored.\n\n"
          "*Reproduction*: the same score for the edit against the ceiling instead of the actor's take: how much of the\n"
          "training takes' mean change the edit carries out (1 = all of it, over the cues whose change is noticeable).\n\n";
    md << (options.labelTargets ? "### Toward each actor style's own label PAD\n\n" : "### Toward the emotion presets\n\n");
  } else {
    md << "\n### " << options.heading << "\n\n";
  }
  md << "| emotion | actor style | pairs | posture: rules only | rules + layer | + tempo | ceiling | reproduction | tempo: applied | ceiling |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  std::map<std::string, std::array<double, kExpressionCueCount>> perCueSum;
  std::map<std::string, std::array<int, kExpressionCueCount>> perCueCount;
  std::vector<std::pair<std::string, std::array<double, kPostureCueCount>>> reproductionRows;  // per style, NaN: never counted
  double layerSum = 0.0, rulesSum = 0.0, ceilSum = 0.0, reproSumAll = 0.0;
  std::map<std::string, int> wrongWay;  // "emotion / style: cue" -> pairs
  int wrongWayChecked = 0;
  int rowsCount = 0;
  for (const EmotionActors& ea : kEmotionActors) {
    for (int ds = 1; ds <= 2; ++ds) {
      const char* style = ea.styles[static_cast<std::size_t>(ds - 1)];
      if (!style) continue;
      EmotionPreset preset = *findEmotionPreset(ea.emotion);
      if (options.labelTargets) preset.pad = kEmotionLabels[*labelOfStyle(style)].pad;
      auto [neutrals, takes] = walksOf(ds, style);
      if (neutrals.empty() || takes.empty()) continue;
      if (static_cast<int>(takes.size()) > options.takesPerStyle) takes.resize(static_cast<std::size_t>(options.takesPerStyle));
      double sumRules = 0, sumLayer = 0, sumCeil = 0, sumTempo = 0, sumTempoCeil = 0, sumRepro = 0, sumTempoPosture = 0;
      std::array<double, kPostureCueCount> reproSum{};
      std::array<int, kPostureCueCount> reproCount{};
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
        const ExpressionCues& actor = data.cues.find(take->stem)->second;
        for (const LabelledWalk* input : neutrals) {
          const ExpressionCues& in = data.cues.find(input->stem)->second;
          ExpressionCues ceiling{};
          for (std::size_t i = 0; i < kExpressionCueCount; ++i) ceiling[i] = in[i] + change[i];
          ControllerSettings rulesOnly = settings, withLayer = settings;
          rulesOnly.expression.enabled = false;
          withLayer.expression.enabled = true;
          auto a = restyleClip(input->clip, foldModels, preset.pad, rulesOnly);
          if (!a) return Error{a.error().code, input->path + ": " + a.error().message};
          auto b = restyleClip(input->clip, foldModels, preset.pad, withLayer);
          if (!b) return Error{b.error().code, input->path + ": " + b.error().message};
          auto ca = measureExpressionCues(a->clip), cb = measureExpressionCues(b->clip);
          if (!ca || !cb) return Error{ErrorCode::kValidationError, input->path + ": cues of the edit could not be measured"};
          const GapClosure gr = gapClosure(in, *ca, actor, 0, kPostureCueCount), gl = gapClosure(in, *cb, actor, 0, kPostureCueCount),
                           gc = gapClosure(in, ceiling, actor, 0, kPostureCueCount), gp = gapClosure(in, *cb, ceiling, 0, kPostureCueCount);
          // Tempo as the restyler applies it (eemc edit --tempo on): the layered edit's steps scaled and
          // the clip retimed by the suggestion, its cues measured.
          auto timed = applyTempo(b->clip, b->tempo);
          if (!timed) return Error{timed.error().code, input->path + ": " + timed.error().message};
          auto ct = measureExpressionCues(*timed);
          if (!ct) return Error{ErrorCode::kValidationError, input->path + ": cues of the retimed edit could not be measured"};
          const ExpressionCues& tempo = *ct;
          const GapClosure gtp = gapClosure(in, tempo, actor, 0, kPostureCueCount);
          sumTempoPosture += gtp.mean;
          const GapClosure gt = gapClosure(in, tempo, actor, kPostureCueCount, kExpressionCueCount),
                           gtc = gapClosure(in, ceiling, actor, kPostureCueCount, kExpressionCueCount);
          sumRules += gr.mean;
          sumLayer += gl.mean;
          sumCeil += gc.mean;
          sumRepro += gp.mean;
          // A cue the actors change noticeably, moved the other way by more than its threshold.
          for (std::size_t i = 0; i < kPostureCueCount; ++i) {
            const double threshold = kExpressionCues[i].threshold, moved = (*cb)[i] - in[i];
            if (!(std::abs(change[i]) >= threshold)) continue;
            ++wrongWayChecked;
            if (moved * change[i] < 0.0 && std::abs(moved) > threshold)
              ++wrongWay[std::string(ea.emotion) + " / " + style + ": " + std::string(kExpressionCues[i].name)];
          }
          for (std::size_t i = 0; i < kPostureCueCount; ++i)
            if (!std::isnan(gp.perCue[i])) {
              reproSum[i] += gp.perCue[i];
              ++reproCount[i];
            }
          sumTempo += gt.mean;
          sumTempoCeil += gtc.mean;
          ++pairs;
          auto& s = perCueSum[ea.emotion];
          auto& n = perCueCount[ea.emotion];
          for (std::size_t i = 0; i < kPostureCueCount; ++i)
            if (!std::isnan(gl.perCue[i])) {
              s[i] += gl.perCue[i];
              ++n[i];
            }
        }
      }
      if (pairs == 0) continue;
      const double p = pairs;
      std::snprintf(buf, sizeof buf, "| %s | %s | %d | %+.2f | %+.2f | %+.2f | %+.2f | %+.2f | %+.2f | %+.2f |\n", ea.emotion, style, pairs,
                    sumRules / p, sumLayer / p, sumTempoPosture / p, sumCeil / p, sumRepro / p, sumTempo / p, sumTempoCeil / p);
      md << buf;
      std::array<double, kPostureCueCount> repro{};
      for (std::size_t i = 0; i < kPostureCueCount; ++i) repro[i] = reproCount[i] > 0 ? reproSum[i] / reproCount[i] : std::nan("");
      reproductionRows.emplace_back(std::string(ea.emotion) + " | " + style, repro);
      reproSumAll += sumRepro / p;
      rulesSum += sumRules / p;
      layerSum += sumLayer / p;
      ceilSum += sumCeil / p;
      ++rowsCount;
    }
  }
  if (rowsCount > 0) {
    std::snprintf(buf, sizeof buf,
                  "\nMean over the %d rows: posture rules only **%+.2f**, rules + layer **%+.2f**, ceiling **%+.2f** (layer / ceiling %.2f); "
                  "reproduction **%+.2f**.\n",
                  rowsCount, rulesSum / rowsCount, layerSum / rowsCount, ceilSum / rowsCount, ceilSum != 0.0 ? layerSum / ceilSum : 0.0,
                  reproSumAll / rowsCount);
    md << buf;
    int wrong = 0;
    for (const auto& [what, n] : wrongWay) wrong += n;
    std::snprintf(buf, sizeof buf, "Cues moved the wrong way by more than their threshold, against the training takes' change: %d of %d", wrong,
                  wrongWayChecked);
    md << buf;
    if (!wrongWay.empty()) {
      md << " (";
      bool first = true;
      for (const auto& [what, n] : wrongWay) {
        md << (first ? "" : "; ") << what << " " << n;
        first = false;
      }
      md << ")";
    }
    md << ".\n";
  }
  if (!options.fullSection) return md.str();
  md << "\nPer cue, rules + layer (mean closure over the pairs where the cue counts; blank: it never did):\n\n";
  appendCueTableHeader(md, "| emotion |", 1);
  for (const EmotionActors& ea : kEmotionActors) {
    std::array<double, kPostureCueCount> closure{};
    for (std::size_t i = 0; i < kPostureCueCount; ++i) {
      const int n = perCueCount[ea.emotion][i];
      closure[i] = n == 0 ? std::nan("") : perCueSum[ea.emotion][i] / n;
    }
    md << "| " << ea.emotion << " |";
    appendClosureCells(md, closure);
    md << "\n";
  }
  md << "\nReproduction per cue, rules + layer (blank: the training change was below the cue's threshold):\n\n";
  appendCueTableHeader(md, "| emotion | actor style |", 2);
  for (const auto& [name, repro] : reproductionRows) {
    md << "| " << name << " |";
    appendClosureCells(md, repro);
    md << "\n";
  }
  md << "\nWhat the actors change (every take of the style minus the same dataset's neutral walks; degrees, or lengths in L):\n\n";
  appendCueTableHeader(md, "| emotion | actor style | takes |", 3);
  for (const EmotionActors& ea : kEmotionActors)
    for (int ds = 1; ds <= 2; ++ds) {
      const char* style = ea.styles[static_cast<std::size_t>(ds - 1)];
      if (!style) continue;
      const auto [neutrals, takes] = walksOf(ds, style);
      if (neutrals.empty() || takes.empty()) continue;
      const ExpressionCues a = meanCues(takes), b = meanCues(neutrals);
      std::array<double, kPostureCueCount> change{};
      for (std::size_t i = 0; i < kPostureCueCount; ++i) change[i] = a[i] - b[i];
      md << "| " << ea.emotion << " | " << style << " | " << takes.size() << " |";
      appendCueValueCells(md, change);
      md << "\n";
    }
  // How far apart the six edits are from one another, on the same inputs (the shipped layer, presets).
  {
    std::array<std::vector<ExpressionCues>, kEmotionActors.size()> edits;
    for (const auto& w : walks) {
      if (w.label != neutral) continue;
      for (std::size_t e = 0; e < kEmotionActors.size(); ++e) {
        auto r = restyleClip(w.clip, models, findEmotionPreset(kEmotionActors[e].emotion)->pad, settings);
        if (!r) return Error{r.error().code, w.path + ": " + r.error().message};
        auto c = measureExpressionCues(r->clip);
        if (!c) return Error{c.error().code, w.path + ": " + c.error().message};
        edits[e].push_back(*c);
      }
    }
    md << "\nHow the six edits differ from one another (the shipped layer, presets, every neutral walk): per pair, the mean\n"
          "difference of each posture cue (second minus first; degrees, or lengths in L) and how many of the 15 cues differ\n"
          "by at least their threshold.\n\n";
    appendCueTableHeader(md, "| pair | cues apart |", 2);
    const std::size_t inputs = edits[0].size();
    for (std::size_t a = 0; a < edits.size(); ++a)
      for (std::size_t b = a + 1; b < edits.size(); ++b) {
        std::array<double, kPostureCueCount> d{};
        for (std::size_t k = 0; k < inputs; ++k)
          for (std::size_t i = 0; i < kPostureCueCount; ++i) d[i] += (edits[b][k][i] - edits[a][k][i]) / static_cast<double>(inputs);
        int apart = 0;
        for (std::size_t i = 0; i < kPostureCueCount; ++i) apart += std::abs(d[i]) >= kExpressionCues[i].threshold;
        md << "| " << kEmotionActors[a].emotion << " / " << kEmotionActors[b].emotion << " | " << apart << " |";
        appendCueValueCells(md, d);
        md << "\n";
      }
  }
  for (const auto& n : data.notes) md << "\n* " << n;
  md << "\n";
  return md.str();
}

}  // namespace eemc::cli
