#pragma once
// The expression layer's pass over one character each frame: it follows the baseline's gait phase,
// blends the layer's styles for the edits on screen and turns the pose's segments by the blend at the
// current phase (ExpressionRig). The controller runs it before the rules; ExpressionSettings say how
// much of the pose the rules and the effort extension still move once the layer has acted.
// create() allocates (one world position per joint); observe() and apply() do not.
#include <algorithm>
#include <cmath>
#include <memory>
#include <span>
#include <vector>

#include <eemc/analysis/gait_phase.hpp>
#include <eemc/core/heading_frame.hpp>
#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/math.hpp>
#include <eemc/core/pad.hpp>
#include <eemc/edit/expression_rig.hpp>
#include <eemc/models/expression_layer.hpp>

namespace eemc {

// How the layer shares the edit with the paper's rules (docs/method.md, "Expression layer").
struct ExpressionSettings {
  // The layer (when the bundle has one): the actors' own posture and arm carriage for the requested
  // emotion, applied before the rules. Off = the paper's rules only.
  bool enabled = true;
  // With the layer on, the rules' displacements are scaled by this (the layer already carries much of
  // what they move) and the head's pitch comes from the layer, not from the neck-pitch rule.
  double rulesShare = 0.25;
  // With the layer on, an effort extension that enlarges the arms', neck's and pelvis' oscillation is
  // scaled by this instead (the layer moves the posture more than the swing's size); one that calms
  // it keeps the rules' share, since the layer already narrows the calm styles' swing.
  double effortShare = 0.5;
  // With the layer on, how far the rules may straighten an arm the layer bends: a wrist target lies no
  // farther from its shoulder than the layered wrist plus this fraction of the way out to the input's
  // reach (0: never straighter than the layer, 1: as straight as the input).
  double rulesReachBack = 0.75;
  // How the layer turns a PAD into label weights: the width of its kernel over the label table, in
  // PAD units; 0 = the layer file's own. Several actor styles share one emotion name at nearly one PAD
  // (dataset-1's stooping "tired" actor and dataset-2's "exhausted" ones are 0.07 apart): the file's
  // width blends them, which is what a preset means across actors; a narrow one (0.03) gives each
  // label's PAD its own actor's style.
  double kernelWidth = 0.0;
  // The suggested tempo measured from the input's own pace: an input slower than any of the actors'
  // neutral walks (the layer's NeutralPace) slows only as far as the emotion would slow the slowest of
  // them, and one faster than all of them speeds up only as far as it would speed up the fastest; the
  // suggestion never turns a slowing emotion into a speed-up. Off: the emotion's ratios whatever the input.
  bool tempoFromInputPace = true;
  // Every field, for the identity of a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.enabled, s.rulesShare, s.effortShare, s.rulesReachBack, s.kernelWidth, s.tempoFromInputPace);
  }
};

template <HumanoidSkeleton Rig>
class ExpressionPass {
 public:
  // The layer's phase-dependent terms fade in over this much steady stepping (and out as fast).
  static constexpr double kPhaseTrustSeconds = 0.5;

  // The input's speed is averaged over about this long (a stride), so its ripple within a step is small.
  static constexpr double kPaceSeconds = 1.0;
  // The neutral pace's range is widened by this share each way before an input counts as beyond it:
  // over one take of a neutral walk the estimates (a second of speed, the phase's stride period) wander
  // 6 to 8 % about the take's own mean, which the range is made of.
  static constexpr double kPaceMargin = 0.1;

  ExpressionPass(std::shared_ptr<const ExpressionRig<Rig>> rig, double bodyScale, int jointCount)
      : rig_(std::move(rig)), phase_(bodyScale), bodyScale_(bodyScale), capturedWorld_(static_cast<std::size_t>(jointCount), Vec3(0.0)) {}

  // A new motion stream: the phase starts again, untrusted.
  void reset() {
    phase_.reset();
    phaseTrust_ = 0.0;
    pace_ = {};
  }

  // Each frame, the baseline's canonical roles and heading frame.
  void observe(const PerRole<Vec3>& roles, const HeadingFrame& heading, double step) {
    phase_.push(roles, heading, step);
    phaseTrust_ = std::clamp(phaseTrust_ + (phase_.current().stepping ? step : -step) / kPhaseTrustSeconds, 0.0, 1.0);
    const Vec3 pelvis = roles[index(Role::kPelvis)];
    if (pace_.started && step > 0.0) {
      const double speed = std::hypot(pelvis.x - pace_.lastPelvis.x, pelvis.z - pace_.lastPelvis.z) / step / bodyScale_;
      pace_.seconds = std::min(kPaceSeconds, pace_.seconds + step);
      pace_.speed += (step / pace_.seconds) * (speed - pace_.speed);  // a plain mean over the first second
    }
    pace_.lastPelvis = pelvis;
    pace_.started = true;
  }

  // Blends the layer's styles for the edits `forEachEdit(visit)` names (it calls visit(pad, share) for
  // each edit on screen) at `intensity`, and applies the blend to the pose and its world kinematics.
  // The world positions before the change are kept (capturedWorld()). Returns whether anything was
  // applied; tempo() is the blend's suggestion, or all 1.
  template <class ForEachEdit>
  bool apply(const ExpressionLayer& layer, const ExpressionSettings& settings, double intensity, ForEachEdit&& forEachEdit,
             std::span<Vec3> translations, std::span<Quat> rotations, std::span<Vec3> worldPos, std::span<Quat> worldRot, const HeadingFrame& heading,
             double bodyScale) {
    tempo_ = TempoSuggestion{};
    mix_.clear();
    forEachEdit([&](const Pad& pad, double share) { layer.addTo(mix_, pad, intensity * share, settings.kernelWidth); });
    if (!(mix_.total() > 0.0)) return false;
    std::copy(worldPos.begin(), worldPos.end(), capturedWorld_.begin());
    if (mix_.weight != blendedFor_.weight) {  // the mix changes only while an edit fades in or out
      layer.blend(mix_, blended_);
      blendedFor_ = mix_;
    }
    ExpressionLayer::evaluate(blended_, phase_.current().phase, sample_, phaseTrust_);
    rig_->apply(translations, rotations, worldPos, worldRot, heading, sample_, bodyScale);
    tempo_ = settings.tempoFromInputPace ? fromInputPace(blended_.tempo, layer.neutralPace()) : blended_.tempo;
    return true;
  }

  // The input's pace: cadence (steps per minute, from the gait phase) and speed (of L per second).
  double inputCadence() const { return 120.0 / phase_.current().strideSeconds; }
  double inputSpeed() const { return pace_.speed; }

  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    // rig_: shared, immutable
    a(s.phase_, s.phaseTrust_, s.pace_.started, s.pace_.lastPelvis, s.pace_.seconds, s.pace_.speed);
    a(s.mix_, s.blendedFor_, s.blended_, s.sample_, s.tempo_, s.capturedWorld_);
  }
  const GaitPhase& gaitPhase() const { return phase_.current(); }
  const TempoSuggestion& tempo() const { return tempo_; }
  const ExpressionSample& sample() const { return sample_; }  // of the last apply()
  std::span<const Vec3> capturedWorld() const { return capturedWorld_; }
  const std::shared_ptr<const ExpressionRig<Rig>>& rig() const { return rig_; }

 private:
  // The emotion's ratio `ratio` of an input going at `input` (ExpressionSettings::tempoFromInputPace),
  // given the neutral walks' range [low, high]: measured from the range's edge when the input lies
  // beyond it on the side the ratio moves toward.
  static double ratioFromPace(double ratio, double input, double low, double high) {
    if (!(input > 0.0)) return ratio;
    if (ratio < 1.0 && input < low) return std::min(1.0, ratio * low / input);
    if (ratio > 1.0 && input > high) return std::max(1.0, ratio * high / input);
    return ratio;
  }
  // The suggestion for this input, faded in with the phase's trust (an input not yet stepping steadily
  // has no pace to measure).
  TempoSuggestion fromInputPace(const TempoSuggestion& ratios, const NeutralPace& neutral) const {
    if (!neutral.present || phaseTrust_ == 0.0) return ratios;
    auto toward = [&](double ratio, double adjusted) { return ratio * std::pow(adjusted / ratio, phaseTrust_); };
    TempoSuggestion t = ratios;
    const double low = 1.0 - kPaceMargin, high = 1.0 + kPaceMargin;
    t.playbackRate =
        toward(ratios.playbackRate, ratioFromPace(ratios.playbackRate, inputCadence(), low * neutral.cadenceLow, high * neutral.cadenceHigh));
    t.speedScale = toward(ratios.speedScale, ratioFromPace(ratios.speedScale, inputSpeed(), low * neutral.speedLow, high * neutral.speedHigh));
    // The steps take what the speed gains beyond the cadence (the blend's own step ratio kept otherwise).
    t.stepLengthScale = ratios.stepLengthScale * (t.speedScale / ratios.speedScale) / (t.playbackRate / ratios.playbackRate);
    return t;
  }

  struct InputPace {
    bool started = false;
    Vec3 lastPelvis{0.0};
    double seconds = 0.0;  // observed, up to kPaceSeconds
    double speed = 0.0;    // of L per second, averaged over the last kPaceSeconds
  };

  std::shared_ptr<const ExpressionRig<Rig>> rig_;  // immutable; shared by copies and siblings
  GaitPhaseEstimator phase_;
  double phaseTrust_ = 0.0;
  double bodyScale_ = 1.0;
  InputPace pace_;
  ExpressionMix mix_, blendedFor_;  // this frame's mix; the mix blended_ was made from
  BlendedExpression blended_;
  ExpressionSample sample_;
  TempoSuggestion tempo_;
  std::vector<Vec3> capturedWorld_;  // the baseline's world positions, kept while the layer changes them
};

}  // namespace eemc
