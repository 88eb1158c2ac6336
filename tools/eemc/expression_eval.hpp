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

// One row of the scores: an actor style of an emotion, summed over its pairs (a neutral walk restyled,
// scored against a held-out take of the style).
struct StyleRow {
  const char* emotion = nullptr;
  const char* style = nullptr;
  Pad target;
  double sumRules = 0, sumLayer = 0, sumCeil = 0, sumTempo = 0, sumTempoCeil = 0, sumRepro = 0, sumTempoPosture = 0;
  std::array<double, kPostureCueCount> reproSum{};
  std::array<int, kPostureCueCount> reproCount{};
  int pairs = 0;
};

// A take held out: the models with the layer learned without it, the other takes' mean change from the
// dataset's neutral walks, and the take's own cues.
struct HeldOutTake {
  std::shared_ptr<const ModelBundle> models;
  ExpressionCues change{};
  const ExpressionCues* actor = nullptr;
};

// The expression section, step by step: the scores per actor style, their summary and (the full
// section) the tables per cue, of the actors' changes and of how the edits differ.
class ExpressionEvaluation {
 public:
  ExpressionEvaluation(const ExpressionData& data, const std::shared_ptr<const ModelBundle>& models, const ControllerSettings& settings,
                       const ExpressionEvalOptions& options)
      : data_(data), walks_(data.walks), models_(models), settings_(settings), options_(options), neutral_(*emotionLabelIndex("neutral")) {}

  Result<std::string> run() {
    writeIntroduction();
    for (const EmotionActors& ea : kEmotionActors) {
      for (int ds = 1; ds <= 2; ++ds) {
        const char* style = ea.styles[static_cast<std::size_t>(ds - 1)];
        if (!style) continue;
        if (Status st = scoreStyle(ea, ds, style); !st) return st.error();
      }
    }
    if (rowsCount_ > 0) writeSummary();
    if (!options_.fullSection) return md_.str();
    writePerCueTable();
    writeReproductionTable();
    writeActorChanges();
    if (Status st = writeEditDifferences(); !st) return st.error();
    for (const auto& n : data_.notes) md_ << "\n* " << n;
    md_ << "\n";
    return md_.str();
  }

 private:
  using Walks = std::vector<const LabelledWalk*>;

  ExpressionCues meanCues(const Walks& of) const {
    ExpressionCues m{};
    for (const auto* w : of)
      for (std::size_t i = 0; i < kExpressionCueCount; ++i) m[i] += data_.cues.find(w->stem)->second[i] / static_cast<double>(of.size());
    return m;
  }

  // A dataset's neutral walks and its takes of one style.
  std::pair<Walks, Walks> walksOf(int dataset, std::string_view style) const {
    std::pair<Walks, Walks> found;
    for (const auto& w : walks_) {
      if (w.name.dataset != dataset) continue;
      if (w.label == neutral_) found.first.push_back(&w);
      if (w.name.style == style) found.second.push_back(&w);
    }
    return found;
  }

  void writeIntroduction() {
    if (options_.fullSection) {
      md_ << "\n## Expression: the edit beside the actors' own walks\n\n"
             "Each neutral walk of a dataset is restyled toward each test emotion and compared with that dataset's actor takes of\n"
             "the emotion (dataset 1: one actor per style, two takes; dataset 2: up to "
          << options_.takesPerStyle
          << " takes per style held out in turn). Scores are gap closures\n"
             "(include/eemc/offline/expression_cues.hpp): per cue 1 - |edit - actor| / |input - actor| over the cues where the actor differs\n"
             "noticeably from the input, then the mean; 1 = lands on the actor, 0 = no change. The layer used for a take was\n"
             "learned without that take. *Ceiling*: the input plus the training takes' mean change (style minus neutral), scored\n"
             "the same way: takes of one style differ, so this is what an edit can expect on a take it never saw. *+ tempo* and\n"
             "*tempo: applied*: the layered edit with the suggested tempo applied as `eemc edit --tempo on` does (steps scaled with\n"
             "the feet planted, then the clip retimed), its posture and its tempo cues (speed, cadence, step length) scored.\n\n"
             "*Reproduction*: the same score for the edit against the ceiling instead of the actor's take: how much of the\n"
             "training takes' mean change the edit carries out (1 = all of it, over the cues whose change is noticeable).\n\n";
      md_ << (options_.labelTargets ? "### Toward each actor style's own label PAD\n\n" : "### Toward the emotion presets\n\n");
    } else {
      md_ << "\n### " << options_.heading << "\n\n";
    }
    md_ << "| emotion | actor style | pairs | posture: rules only | rules + layer | + tempo | ceiling | reproduction | tempo: applied | ceiling |\n"
           "|---|---|---|---|---|---|---|---|---|---|\n";
  }

  // One actor style of one dataset: every held-out take against every neutral walk, written as a row.
  Status scoreStyle(const EmotionActors& ea, int ds, const char* style) {
    EmotionPreset preset = *findEmotionPreset(ea.emotion);
    if (options_.labelTargets) preset.pad = kEmotionLabels[*labelOfStyle(style)].pad;
    auto [neutrals, takes] = walksOf(ds, style);
    if (neutrals.empty() || takes.empty()) return {};
    if (static_cast<int>(takes.size()) > options_.takesPerStyle) takes.resize(static_cast<std::size_t>(options_.takesPerStyle));
    StyleRow row;
    row.emotion = ea.emotion;
    row.style = style;
    row.target = preset.pad;
    for (const LabelledWalk* take : takes) {
      auto held = holdOut(*take, ds, style, neutrals);
      if (!held) return held.error();
      for (const LabelledWalk* input : neutrals)
        if (Status st = scorePair(*held, *input, row); !st) return st;
    }
    if (row.pairs > 0) addRow(row);
    return {};
  }

  // The layer without this take, and the change the other takes of its style show.
  Result<HeldOutTake> holdOut(const LabelledWalk& take, int ds, const char* style, const Walks& neutrals) const {
    auto layer = learnExpressionLayer(statsOf(walks_, take.stem));
    if (!layer) return layer.error();
    auto fold = std::make_shared<ModelBundle>(*models_);
    fold->setExpressionLayer(*layer);
    HeldOutTake held;
    held.models = fold;
    Walks trainTakes;
    for (const auto& w : walks_)
      if (w.name.dataset == ds && w.name.style == style && w.stem != take.stem) trainTakes.push_back(&w);
    const ExpressionCues a = meanCues(trainTakes), b = meanCues(neutrals);
    for (std::size_t i = 0; i < kExpressionCueCount; ++i) held.change[i] = a[i] - b[i];
    held.actor = &data_.cues.find(take.stem)->second;
    return held;
  }

  // One neutral walk restyled (rules only, with the layer, with the layer and the tempo) and scored
  // against the held-out take and the ceiling.
  Status scorePair(const HeldOutTake& held, const LabelledWalk& input, StyleRow& row) {
    const ExpressionCues& actor = *held.actor;
    const ExpressionCues& change = held.change;
    const ExpressionCues& in = data_.cues.find(input.stem)->second;
    ExpressionCues ceiling{};
    for (std::size_t i = 0; i < kExpressionCueCount; ++i) ceiling[i] = in[i] + change[i];
    ControllerSettings rulesOnly = settings_, withLayer = settings_;
    rulesOnly.expression.enabled = false;
    withLayer.expression.enabled = true;
    auto a = restyleClip(input.clip, held.models, row.target, rulesOnly);
    if (!a) return Error{a.error().code, input.path + ": " + a.error().message};
    auto b = restyleClip(input.clip, held.models, row.target, withLayer);
    if (!b) return Error{b.error().code, input.path + ": " + b.error().message};
    auto ca = measureExpressionCues(a->clip), cb = measureExpressionCues(b->clip);
    if (!ca || !cb) return Error{ErrorCode::kValidationError, input.path + ": cues of the edit could not be measured"};
    const GapClosure gr = gapClosure(in, *ca, actor, 0, kPostureCueCount), gl = gapClosure(in, *cb, actor, 0, kPostureCueCount),
                     gc = gapClosure(in, ceiling, actor, 0, kPostureCueCount), gp = gapClosure(in, *cb, ceiling, 0, kPostureCueCount);
    // Tempo as the restyler applies it (eemc edit --tempo on): the layered edit's steps scaled and
    // the clip retimed by the suggestion, its cues measured.
    auto timed = applyTempo(b->clip, b->tempo);
    if (!timed) return Error{timed.error().code, input.path + ": " + timed.error().message};
    auto ct = measureExpressionCues(*timed);
    if (!ct) return Error{ErrorCode::kValidationError, input.path + ": cues of the retimed edit could not be measured"};
    const ExpressionCues& tempo = *ct;
    const GapClosure gtp = gapClosure(in, tempo, actor, 0, kPostureCueCount);
    row.sumTempoPosture += gtp.mean;
    const GapClosure gt = gapClosure(in, tempo, actor, kPostureCueCount, kExpressionCueCount),
                     gtc = gapClosure(in, ceiling, actor, kPostureCueCount, kExpressionCueCount);
    row.sumRules += gr.mean;
    row.sumLayer += gl.mean;
    row.sumCeil += gc.mean;
    row.sumRepro += gp.mean;
    countWrongWay(row, in, *cb, change);
    for (std::size_t i = 0; i < kPostureCueCount; ++i)
      if (!std::isnan(gp.perCue[i])) {
        row.reproSum[i] += gp.perCue[i];
        ++row.reproCount[i];
      }
    row.sumTempo += gt.mean;
    row.sumTempoCeil += gtc.mean;
    ++row.pairs;
    auto& s = perCueSum_[row.emotion];
    auto& n = perCueCount_[row.emotion];
    for (std::size_t i = 0; i < kPostureCueCount; ++i)
      if (!std::isnan(gl.perCue[i])) {
        s[i] += gl.perCue[i];
        ++n[i];
      }
    return {};
  }

  // A cue the actors change noticeably, moved the other way by more than its threshold.
  void countWrongWay(const StyleRow& row, const ExpressionCues& in, const ExpressionCues& edit, const ExpressionCues& change) {
    for (std::size_t i = 0; i < kPostureCueCount; ++i) {
      const double threshold = kExpressionCues[i].threshold, moved = edit[i] - in[i];
      if (!(std::abs(change[i]) >= threshold)) continue;
      ++wrongWayChecked_;
      if (moved * change[i] < 0.0 && std::abs(moved) > threshold)
        ++wrongWay_[std::string(row.emotion) + " / " + row.style + ": " + std::string(kExpressionCues[i].name)];
    }
  }

  void addRow(const StyleRow& r) {
    char buf[512];
    const double p = r.pairs;
    std::snprintf(buf, sizeof buf, "| %s | %s | %d | %+.2f | %+.2f | %+.2f | %+.2f | %+.2f | %+.2f | %+.2f |\n", r.emotion, r.style, r.pairs,
                  r.sumRules / p, r.sumLayer / p, r.sumTempoPosture / p, r.sumCeil / p, r.sumRepro / p, r.sumTempo / p, r.sumTempoCeil / p);
    md_ << buf;
    std::array<double, kPostureCueCount> repro{};
    for (std::size_t i = 0; i < kPostureCueCount; ++i) repro[i] = r.reproCount[i] > 0 ? r.reproSum[i] / r.reproCount[i] : std::nan("");
    reproductionRows_.emplace_back(std::string(r.emotion) + " | " + r.style, repro);
    reproSumAll_ += r.sumRepro / p;
    rulesSum_ += r.sumRules / p;
    layerSum_ += r.sumLayer / p;
    ceilSum_ += r.sumCeil / p;
    ++rowsCount_;
  }

  void writeSummary() {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "\nMean over the %d rows: posture rules only **%+.2f**, rules + layer **%+.2f**, ceiling **%+.2f** (layer / ceiling %.2f); "
                  "reproduction **%+.2f**.\n",
                  rowsCount_, rulesSum_ / rowsCount_, layerSum_ / rowsCount_, ceilSum_ / rowsCount_, ceilSum_ != 0.0 ? layerSum_ / ceilSum_ : 0.0,
                  reproSumAll_ / rowsCount_);
    md_ << buf;
    int wrong = 0;
    for (const auto& [what, n] : wrongWay_) wrong += n;
    std::snprintf(buf, sizeof buf, "Cues moved the wrong way by more than their threshold, against the training takes' change: %d of %d", wrong,
                  wrongWayChecked_);
    md_ << buf;
    if (!wrongWay_.empty()) {
      md_ << " (";
      bool first = true;
      for (const auto& [what, n] : wrongWay_) {
        md_ << (first ? "" : "; ") << what << " " << n;
        first = false;
      }
      md_ << ")";
    }
    md_ << ".\n";
  }

  void writePerCueTable() {
    md_ << "\nPer cue, rules + layer (mean closure over the pairs where the cue counts; blank: it never did):\n\n";
    appendCueTableHeader(md_, "| emotion |", 1);
    for (const EmotionActors& ea : kEmotionActors) {
      std::array<double, kPostureCueCount> closure{};
      for (std::size_t i = 0; i < kPostureCueCount; ++i) {
        const int n = perCueCount_[ea.emotion][i];
        closure[i] = n == 0 ? std::nan("") : perCueSum_[ea.emotion][i] / n;
      }
      md_ << "| " << ea.emotion << " |";
      appendClosureCells(md_, closure);
      md_ << "\n";
    }
  }

  void writeReproductionTable() {
    md_ << "\nReproduction per cue, rules + layer (blank: the training change was below the cue's threshold):\n\n";
    appendCueTableHeader(md_, "| emotion | actor style |", 2);
    for (const auto& [name, repro] : reproductionRows_) {
      md_ << "| " << name << " |";
      appendClosureCells(md_, repro);
      md_ << "\n";
    }
  }

  void writeActorChanges() {
    md_ << "\nWhat the actors change (every take of the style minus the same dataset's neutral walks; degrees, or lengths in L):\n\n";
    appendCueTableHeader(md_, "| emotion | actor style | takes |", 3);
    for (const EmotionActors& ea : kEmotionActors)
      for (int ds = 1; ds <= 2; ++ds) {
        const char* style = ea.styles[static_cast<std::size_t>(ds - 1)];
        if (!style) continue;
        const auto [neutrals, takes] = walksOf(ds, style);
        if (neutrals.empty() || takes.empty()) continue;
        const ExpressionCues a = meanCues(takes), b = meanCues(neutrals);
        std::array<double, kPostureCueCount> change{};
        for (std::size_t i = 0; i < kPostureCueCount; ++i) change[i] = a[i] - b[i];
        md_ << "| " << ea.emotion << " | " << style << " | " << takes.size() << " |";
        appendCueValueCells(md_, change);
        md_ << "\n";
      }
  }

  // How far apart the six edits are from one another, on the same inputs (the shipped layer, presets).
  Status writeEditDifferences() {
    std::array<std::vector<ExpressionCues>, kEmotionActors.size()> edits;
    for (const auto& w : walks_) {
      if (w.label != neutral_) continue;
      for (std::size_t e = 0; e < kEmotionActors.size(); ++e) {
        auto r = restyleClip(w.clip, models_, findEmotionPreset(kEmotionActors[e].emotion)->pad, settings_);
        if (!r) return Error{r.error().code, w.path + ": " + r.error().message};
        auto c = measureExpressionCues(r->clip);
        if (!c) return Error{c.error().code, w.path + ": " + c.error().message};
        edits[e].push_back(*c);
      }
    }
    md_ << "\nHow the six edits differ from one another (the shipped layer, presets, every neutral walk): per pair, the mean\n"
           "difference of each posture cue (second minus first; degrees, or lengths in L) and how many of the 15 cues differ\n"
           "by at least their threshold.\n\n";
    appendCueTableHeader(md_, "| pair | cues apart |", 2);
    const std::size_t inputs = edits[0].size();
    for (std::size_t a = 0; a < edits.size(); ++a)
      for (std::size_t b = a + 1; b < edits.size(); ++b) {
        std::array<double, kPostureCueCount> d{};
        for (std::size_t k = 0; k < inputs; ++k)
          for (std::size_t i = 0; i < kPostureCueCount; ++i) d[i] += (edits[b][k][i] - edits[a][k][i]) / static_cast<double>(inputs);
        int apart = 0;
        for (std::size_t i = 0; i < kPostureCueCount; ++i) apart += std::abs(d[i]) >= kExpressionCues[i].threshold;
        md_ << "| " << kEmotionActors[a].emotion << " / " << kEmotionActors[b].emotion << " | " << apart << " |";
        appendCueValueCells(md_, d);
        md_ << "\n";
      }
    return {};
  }

  const ExpressionData& data_;
  const std::vector<LabelledWalk>& walks_;
  const std::shared_ptr<const ModelBundle>& models_;
  const ControllerSettings& settings_;
  const ExpressionEvalOptions& options_;
  const std::size_t neutral_;
  std::ostringstream md_;
  // Summed over the rows, for the summary and the tables per cue.
  std::map<std::string, std::array<double, kExpressionCueCount>> perCueSum_;
  std::map<std::string, std::array<int, kExpressionCueCount>> perCueCount_;
  std::vector<std::pair<std::string, std::array<double, kPostureCueCount>>> reproductionRows_;  // per style, NaN: never counted
  double layerSum_ = 0.0, rulesSum_ = 0.0, ceilSum_ = 0.0, reproSumAll_ = 0.0;
  std::map<std::string, int> wrongWay_;  // "emotion / style: cue" -> pairs
  int wrongWayChecked_ = 0;
  int rowsCount_ = 0;
};

inline Result<std::string> evaluateExpression(const ExpressionData& data, const std::shared_ptr<const ModelBundle>& models,
                                              ControllerSettings settings, ExpressionEvalOptions options = {}) {
  return ExpressionEvaluation(data, models, settings, options).run();
}

}  // namespace eemc::cli
