#pragma once
// The expression layer: how the actors' emotional walks differ from their neutral walks, learned from
// the labelled clips (tools: `eemc learn-expression`), per emotion label, as smooth functions of the gait
// phase. It acts on body segment directions in the heading frame, never on a rig's joint axes, so one
// layer serves any humanoid:
//   * a swing per segment (lower trunk, upper trunk, head, upper arms, forearms): the rotation, as a
//     rotation vector in the heading frame (lateral, up, forward), that takes the neutral walks' mean
//     direction of the segment at this phase to the label's;
//   * the pelvis height change at this phase (of the body scale L), the stance width change (of L);
//   * tempo ratios against the neutral walks: cadence, speed, step length.
// Each phase function is a mean plus two harmonics: c0 + c1 cos 2 pi phase + c2 sin 2 pi phase +
// c3 cos 4 pi phase + c4 sin 4 pi phase.
//
// Run time: a requested PAD becomes label weights (a Gaussian kernel over the label table's PADs,
// normalised, neutral included as no change), an ExpressionMix accumulates them (several edits fading
// into each other add their weights), blend() combines the mix's styles into one, each cue at the
// strength of the labels that show it, and evaluate() gives its change at a phase. Nothing here
// allocates after loading. The file format (`eemc-expression`, version 1) is in docs/model-format.md.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <string_view>

#include <eemc/core/math.hpp>
#include <eemc/core/pad.hpp>
#include <eemc/core/result.hpp>
#include <eemc/models/emotion_labels.hpp>

namespace eemc {

enum class ExpressionSegment : std::uint8_t { kLowerTrunk, kUpperTrunk, kHead, kLeftUpperArm, kRightUpperArm, kLeftForearm, kRightForearm };
inline constexpr std::size_t kExpressionSegmentCount = 7;
inline constexpr std::array<std::string_view, kExpressionSegmentCount> kExpressionSegmentNames = {
    "lower_trunk", "upper_trunk", "head", "l_upper_arm", "r_upper_arm", "l_forearm", "r_forearm"};
inline constexpr std::size_t kPhaseTerms = 5;  // mean and two harmonics
inline constexpr std::size_t kLabelCount = kEmotionLabels.size();

// The phase basis: 1, cos 2 pi phase, sin 2 pi phase, cos 4 pi phase, sin 4 pi phase.
inline std::array<double, kPhaseTerms> phaseBasis(double phase) {
  const double a = 2.0 * kPi * phase;
  const double c1 = std::cos(a), s1 = std::sin(a);
  return {1.0, c1, s1, c1 * c1 - s1 * s1, 2.0 * s1 * c1};
}

struct ExpressionStyle {
  bool present = false;                                                        // learned from data; an absent label changes nothing
  int clips = 0;                                                               // training clips behind it
  std::array<std::array<Vec3, kPhaseTerms>, kExpressionSegmentCount> swing{};  // radians, heading frame
  std::array<double, kPhaseTerms> pelvisHeight{};                              // of L
  double stanceWidth = 0.0;                                                    // of L
  double cadenceRatio = 1.0, speedRatio = 1.0, stepLengthRatio = 1.0;
};

// How fast the actors' neutral walks went, straight and turning: the range of their cadence and speed.
// Within it the actors kept each emotion's tempo ratio (on their turns, slower by a tenth, the ratios
// held); an input beyond it is measured from the range's edge, so a walk already slower than any
// neutral take slows less (ExpressionPass). Absent (a layer without it): the ratios whatever the input.
struct NeutralPace {
  bool present = false;
  double cadenceLow = 0.0, cadenceHigh = 0.0;  // steps per minute
  double speedLow = 0.0, speedHigh = 0.0;      // of L per second
};

// Blended change at one phase, what the rig applies.
struct ExpressionSample {
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.swing, s.pelvisHeight, s.stanceWidth, s.weight);
  }
  std::array<Vec3, kExpressionSegmentCount> swing{};  // rotation vectors, heading frame
  double pelvisHeight = 0.0;                          // of L
  double stanceWidth = 0.0;                           // of L
  double weight = 0.0;                                // total label weight behind it (0: nothing to do)
};

// Suggested tempo for the game's own locomotion (1 = unchanged).
struct TempoSuggestion {
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.playbackRate, s.speedScale, s.stepLengthScale);
  }
  double playbackRate = 1.0;  // cadence ratio: play the walk cycle this much faster
  double speedScale = 1.0;    // root speed ratio
  double stepLengthScale = 1.0;
};

// The styles of a mix added into one (ExpressionLayer::blend).
struct BlendedExpression {
  std::array<std::array<Vec3, kPhaseTerms>, kExpressionSegmentCount> swing{};
  std::array<double, kPhaseTerms> pelvisHeight{};
  double stanceWidth = 0.0;
  double weight = 0.0;
  TempoSuggestion tempo;
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.swing, s.pelvisHeight, s.stanceWidth, s.weight, s.tempo);
  }
};

struct ExpressionMix {
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.weight);
  }
  std::array<double, kLabelCount> weight{};
  void clear() { weight.fill(0.0); }
  double total() const {
    double t = 0.0;
    for (double w : weight) t += w;
    return t;
  }
};

namespace detail {
inline double cueSize(double x) { return std::abs(x); }
inline double cueSize(const Vec3& v) { return glm::length(v); }
}  // namespace detail

class ExpressionLayer {
 public:
  static constexpr std::string_view kFormat = "eemc-expression";
  static constexpr int kFormatVersion = 1;
  static constexpr double kDefaultKernelWidth = 0.2;  // PAD units
  static constexpr double kMinKernelWidth = 0.01, kMaxKernelWidth = 2.0;

  // The layer from already-learned styles (the learner's output, a binary pack's contents); validated
  // like a loaded file; `sourceName` opens its error messages. Reading and writing the JSON file:
  // <eemc/io/expression_layer_json.hpp>.
  static Result<ExpressionLayer> fromStyles(const std::array<ExpressionStyle, kLabelCount>& styles, double kernelWidth = kDefaultKernelWidth,
                                            std::string_view sourceName = "expression layer", const NeutralPace& pace = {});

  const ExpressionStyle& style(std::size_t label) const { return styles_[label]; }
  double kernelWidth() const { return kernelWidth_; }
  const NeutralPace& neutralPace() const { return pace_; }

  // Adds `weight` times the PAD's label weights (which sum to 1) to the mix; `kernelWidth` > 0
  // replaces the layer's own width.
  void addTo(ExpressionMix& mix, const Pad& pad, double weight, double kernelWidth = 0.0) const {
    const double width = kernelWidth > 0.0 ? kernelWidth : kernelWidth_;
    std::array<double, kLabelCount> k{};
    double sum = 0.0, best = 1e300;
    for (std::size_t l = 0; l < kLabelCount; ++l) {
      const Pad& q = kEmotionLabels[l].pad;
      k[l] = (pad.p - q.p) * (pad.p - q.p) + (pad.a - q.a) * (pad.a - q.a) + (pad.d - q.d) * (pad.d - q.d);
      best = std::min(best, k[l]);
    }
    // Relative to the nearest label, so a PAD far from every label still gets weights that sum to 1.
    for (std::size_t l = 0; l < kLabelCount; ++l) {
      k[l] = std::exp(-(k[l] - best) / (2.0 * width * width));
      sum += k[l];
    }
    for (std::size_t l = 0; l < kLabelCount; ++l) mix.weight[l] += weight * k[l] / sum;
  }

  // The mix's styles added into one. Each cue (a segment's mean swing, its swing over the stride, the
  // pelvis height's mean and its bounce, the stance width, each tempo ratio's logarithm) is averaged
  // over the labels with weights proportional to the fourth power of the label's mix weight times the
  // size of that label's own change of the cue (plus kCueSizeFloor), then scaled by the mix's total
  // label weight: a cue one actor of the emotion shows strongly and another hardly at all is carried at
  // nearly the first's strength, not halved by the second, while the neutral label's weight still fades
  // the whole change. The fourth power keeps a label the kernel gives a small share from pulling a cue
  // by the size of its change (a kernel of width 0.03 gives tired_2 0.94 and tired 0.06). A mix of one
  // label is that label times its weight. It changes only when the mix does (an edit fading in or out),
  // so a caller blends once and evaluates the blend every frame.
  void blend(const ExpressionMix& mix, BlendedExpression& out) const {
    out = BlendedExpression{};
    std::array<double, kLabelCount> w{};
    double emotional = 0.0;
    for (std::size_t l = 0; l < kLabelCount; ++l) {
      out.weight += mix.weight[l];
      if (!styles_[l].present) continue;
      w[l] = mix.weight[l];
      emotional += mix.weight[l];
    }
    if (emotional == 0.0) return;
    for (std::size_t s = 0; s < kExpressionSegmentCount; ++s) {
      averageCue(
          w, emotional, 0, 1, [&](const ExpressionStyle& st, std::size_t t) { return st.swing[s][t]; }, out.swing[s].data());
      averageCue(
          w, emotional, 1, kPhaseTerms, [&](const ExpressionStyle& st, std::size_t t) { return st.swing[s][t]; }, out.swing[s].data());
    }
    averageCue(
        w, emotional, 0, 1, [](const ExpressionStyle& st, std::size_t t) { return st.pelvisHeight[t]; }, out.pelvisHeight.data());
    averageCue(
        w, emotional, 1, kPhaseTerms, [](const ExpressionStyle& st, std::size_t t) { return st.pelvisHeight[t]; }, out.pelvisHeight.data());
    averageCue(
        w, emotional, 0, 1, [](const ExpressionStyle& st, std::size_t) { return st.stanceWidth; }, &out.stanceWidth);
    // Ratios blend geometrically (a half-weighted 0.5x cadence is 0.71x, not 0.75x).
    double logRatio[3] = {};
    averageCue(
        w, emotional, 0, 1, [](const ExpressionStyle& st, std::size_t) { return std::log(st.cadenceRatio); }, &logRatio[0]);
    averageCue(
        w, emotional, 0, 1, [](const ExpressionStyle& st, std::size_t) { return std::log(st.speedRatio); }, &logRatio[1]);
    averageCue(
        w, emotional, 0, 1, [](const ExpressionStyle& st, std::size_t) { return std::log(st.stepLengthRatio); }, &logRatio[2]);
    out.tempo = {std::exp(logRatio[0]), std::exp(logRatio[1]), std::exp(logRatio[2])};
  }

  // The blend's change at a phase. `harmonics` in [0, 1] scales the phase-dependent terms (0: the
  // mean change only, for when the phase is not known).
  static void evaluate(const BlendedExpression& blended, double phase, ExpressionSample& out, double harmonics = 1.0) {
    auto b = phaseBasis(phase);
    for (std::size_t t = 1; t < kPhaseTerms; ++t) b[t] *= harmonics;
    out = ExpressionSample{};
    out.weight = blended.weight;
    for (std::size_t s = 0; s < kExpressionSegmentCount; ++s)
      for (std::size_t t = 0; t < kPhaseTerms; ++t) out.swing[s] += b[t] * blended.swing[s][t];
    for (std::size_t t = 0; t < kPhaseTerms; ++t) out.pelvisHeight += b[t] * blended.pelvisHeight[t];
    out.stanceWidth = blended.stanceWidth;
  }

  // Both in one step, and the tempo alone, for callers that do not keep a blend.
  void evaluate(const ExpressionMix& mix, double phase, ExpressionSample& out, double harmonics = 1.0) const {
    BlendedExpression blended;
    blend(mix, blended);
    evaluate(blended, phase, out, harmonics);
  }
  TempoSuggestion tempo(const ExpressionMix& mix) const {
    BlendedExpression blended;
    blend(mix, blended);
    return blended.tempo;
  }

 private:
  friend struct ExpressionLayerReader;

  // Added to every label's change of a cue when weighing it (radians, body scales or log ratios alike):
  // a label that leaves a cue unchanged still dilutes it, so the blend stays continuous as a weight
  // goes to 0 (without it, a label of tiny weight would carry a cue at full strength whenever every
  // other label left that cue exactly unchanged).
  static constexpr double kCueSizeFloor = 1e-3;
  // The blend's average of one cue (see blend()): terms [first, last), read from each style by `term`,
  // weighted by the label's weight to the fourth times the size of its change over those terms, scaled by
  // `emotional`, the mix's total weight on labels that carry a style.
  template <class Term, class Value>
  void averageCue(const std::array<double, kLabelCount>& weight, double emotional, std::size_t first, std::size_t last, Term term, Value* out) const {
    std::array<double, kLabelCount> share{};
    double total = 0.0;
    for (std::size_t l = 0; l < kLabelCount; ++l) {
      if (weight[l] == 0.0) continue;
      double squared = 0.0;
      for (std::size_t t = first; t < last; ++t) {
        const double size = detail::cueSize(term(styles_[l], t));
        squared += size * size;
      }
      const double w2 = weight[l] * weight[l];
      share[l] = w2 * w2 * (std::sqrt(squared) + kCueSizeFloor);
      total += share[l];
    }
    if (!(total > 0.0)) return;
    for (std::size_t t = first; t < last; ++t) {
      Value sum{};
      for (std::size_t l = 0; l < kLabelCount; ++l)
        if (share[l] != 0.0) sum += (share[l] / total) * term(styles_[l], t);
      out[t] = emotional * sum;
    }
  }
  std::array<ExpressionStyle, kLabelCount> styles_{};
  double kernelWidth_ = kDefaultKernelWidth;
  NeutralPace pace_;
};

}  // namespace eemc

#include <eemc/models/impl/expression_layer_impl.hpp>
