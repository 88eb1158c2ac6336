#pragma once
// The gait recogniser: our second judge of an edit, independent of the classifier the edit is steered
// by. It names the emotion a walk shows among the six presets and Neutral, from the expression cues
// (posture, arm carriage, stance, bounce and tempo in the heading frame: another family than the LMA
// features), read over windows of the clip, each window's cues taken relative to a neutral reference
// of the same actor (a viewer who has seen that actor walk). Trained offline on the actors' labelled
// walks (tools/train/train_recogniser.py; the neutral walks' even takes are kept out: they are what it
// judges edits of), stored as a linear softmax in the MLP format, never used by synthesis. Allocates
// freely.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <eemc/models/emotion_labels.hpp>
#include <eemc/models/mlp.hpp>
#include <eemc/offline/expression_cues.hpp>

namespace eemc {

inline constexpr std::size_t kRecogniserClassCount = 7;
inline constexpr std::array<std::string_view, kRecogniserClassCount> kRecogniserClasses = {"Neutral", "Sad",   "Confident", "Tired",
                                                                                           "Afraid",  "Angry", "Happy"};
inline constexpr double kRecogniserWindowSeconds = 2.4, kRecogniserHopSeconds = 0.6;

// The recogniser class a label display name belongs to ("Tired" covers both tired labels); none for
// labels that are not a preset (Proud, Exhausted, Active).
inline std::optional<std::size_t> recogniserClassOf(std::string_view display) {
  for (std::size_t c = 0; c < kRecogniserClassCount; ++c)
    if (kRecogniserClasses[c] == display) return c;
  return std::nullopt;
}

// Which clips train the recogniser: every emotional take (dataset-1 has two walks per emotion, too few
// to spare one), and the neutral walks' odd takes ("..._001"); the neutral walks' even takes are held
// out, so that the walks whose edits it judges are unseen. Its ceiling on the actors' clips is measured
// leaving each clip out in turn (the trainer's report).
inline bool isRecogniserTrainingClip(std::string_view stem, std::size_t recogniserClass) {
  if (recogniserClass != 0) return true;
  const auto u = stem.rfind('_');
  if (u == std::string_view::npos || u + 1 >= stem.size()) return false;
  int take = 0;
  for (char ch : stem.substr(u + 1)) {
    if (ch < '0' || ch > '9') return false;
    take = take * 10 + (ch - '0');
  }
  return take % 2 == 1;
}

// The frame ranges [first, last) the recogniser reads: windows of kRecogniserWindowSeconds every
// kRecogniserHopSeconds whose frames are at least half stepping, or the whole clip when none is.
inline std::vector<std::array<std::size_t, 2>> recogniserWindows(const ExpressionCueTrack& track) {
  const std::size_t n = track.frames.size();
  const auto window = static_cast<std::size_t>(std::lround(kRecogniserWindowSeconds / track.frameTime));
  const auto hop = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(kRecogniserHopSeconds / track.frameTime)));
  std::vector<std::array<std::size_t, 2>> out;
  for (std::size_t first = 0; window >= 2 && first + window <= n; first += hop) {
    std::size_t stepping = 0;
    for (std::size_t f = first; f < first + window; ++f) stepping += track.frames[f].stepping;
    if (2 * stepping >= window) out.push_back({first, first + window});
  }
  if (out.empty()) out.push_back({0, n});
  return out;
}

// The cues of one window relative to a reference (the same actor's neutral walking).
inline ExpressionCues relativeCues(const ExpressionCues& cues, const ExpressionCues& reference) {
  ExpressionCues d{};
  for (std::size_t i = 0; i < kExpressionCueCount; ++i) d[i] = cues[i] - reference[i];
  return d;
}

struct RecognisedEmotion {
  std::array<double, kRecogniserClassCount> probability{};  // mean over the windows
  std::size_t best = 0;                                     // index into kRecogniserClasses
  int windows = 0;
};

class GaitRecogniser {
 public:
  // A linear or deeper network from kExpressionCueCount relative cues to kRecogniserClassCount logits.
  static Result<GaitRecogniser> fromMlp(Mlp mlp, std::string_view sourceName = "gait recogniser") {
    if (mlp.inputSize() != kExpressionCueCount || mlp.outputSize() != kRecogniserClassCount)
      return makeError(ErrorCode::kValidationError, std::string(sourceName) + ": a gait recogniser reads " + std::to_string(kExpressionCueCount) +
                                                        " cues and gives " + std::to_string(kRecogniserClassCount) +
                                                        " class scores, this network has " + std::to_string(mlp.inputSize()) + " inputs and " +
                                                        std::to_string(mlp.outputSize()) + " outputs");
    GaitRecogniser r;
    r.mlp_ = std::move(mlp);
    return r;
  }

  // The class probabilities of one window's relative cues (`ws` from this recogniser's network).
  Result<std::array<double, kRecogniserClassCount>> probabilities(const ExpressionCues& relative, Mlp::Workspace& ws) const {
    std::array<double, kRecogniserClassCount> logit{};
    if (Status st = mlp_.predict(relative, logit, ws); !st) return st.error();
    const double top = *std::max_element(logit.begin(), logit.end());
    double sum = 0.0;
    for (double& v : logit) sum += (v = std::exp(v - top));
    for (double& v : logit) v /= sum;
    return logit;
  }

  // A clip's reading: every window's probabilities averaged, the best class.
  Result<RecognisedEmotion> recognise(const ExpressionCueTrack& track, const ExpressionCues& reference) const {
    RecognisedEmotion out;
    Mlp::Workspace ws = mlp_.makeWorkspace();
    for (const auto& w : recogniserWindows(track)) {
      auto p = probabilities(relativeCues(summariseExpressionCues(track, w[0], w[1]), reference), ws);
      if (!p) return p.error();
      for (std::size_t c = 0; c < kRecogniserClassCount; ++c) out.probability[c] += (*p)[c];
      ++out.windows;
    }
    for (double& v : out.probability) v /= out.windows;
    out.best = static_cast<std::size_t>(std::max_element(out.probability.begin(), out.probability.end()) - out.probability.begin());
    return out;
  }
  Result<RecognisedEmotion> recognise(const BvhClip& clip, const ExpressionCues& reference) const {
    auto track = measureExpressionCueTrack(clip);
    if (!track) return track.error();
    return recognise(*track, reference);
  }

 private:
  Mlp mlp_;
};

}  // namespace eemc
