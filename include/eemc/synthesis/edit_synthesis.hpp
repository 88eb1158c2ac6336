#pragma once
// Synthesis of an edit, spread over frames: given a target PAD, the generator's target features, then
// the rule coefficients fitted one per step against the recorded baseline features, then the effort
// coefficient. Each step() does one stage, so no frame waits for the whole fit. A coefficient its user
// does not read (RuleFitMask) is not fitted and stays 1, taking no stage. Requests are
// coalesced: asking again for the target being synthesised (or already done) changes nothing, and a new
// target asked for meanwhile is synthesised right after the current one, so an edit always arrives
// even when a game sets its target every frame. Fixed size after construction: step() never allocates.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <eemc/core/pad.hpp>
#include <eemc/core/powell_minimizer.hpp>
#include <eemc/core/result.hpp>
#include <eemc/edit/effort_extension.hpp>
#include <eemc/edit/rule_coefficients.hpp>
#include <eemc/models/model_bundle.hpp>

namespace eemc {

enum class GeneratorMode { kAutoencoder, kDirect };
enum class SynthesisStatus { kIdle, kInProgress, kReady };

inline const char* toString(SynthesisStatus s) {
  return s == SynthesisStatus::kIdle ? "idle" : s == SynthesisStatus::kInProgress ? "in progress" : "ready";
}

// What synthesis produces: the rules' coefficients and the effort for one target.
struct SynthesizedEdit {
  Pad pad;
  RuleCoefficients coefficients = kNeutralCoefficients;
  double effort = 1.0;
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.pad, s.coefficients, s.effort);
  }
};

struct EditSynthesisSettings {
  GeneratorMode generator = GeneratorMode::kDirect;
  bool fitEffort = true;         // also fit the effort coefficient (off: the effort stays 1)
  int baselineCapacity = 60;     // baseline keyframes kept for the fit (the most recent)
  int minBaselineKeyframes = 6;  // synthesis waits for this much baseline
  PowellSettings powell;
  // Every field, for the identity of a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a.enumeration(s.generator, GeneratorMode::kDirect, "the generator mode is out of range");
    a(s.fitEffort, s.baselineCapacity, s.minBaselineKeyframes, s.powell);
  }
};

// Which rule coefficients a synthesis fits (true) or leaves at 1 (false).
using RuleFitMask = std::array<bool, kRuleCoefficientCount>;
inline constexpr RuleFitMask kFitEveryRule = {true, true, true, true, true, true, true};
// With the expression layer on, the layer carries the pelvis height and the trunk's bend, which the
// pelvis and neck-base rules fitted to 1 +- 0.004 on every walk, rig and emotion, and the head's
// pitch, which replaces the neck-pitch rule: those three are not fitted.
inline constexpr RuleFitMask kFitRulesBesideLayer = {false, false, true, true, true, true, false};

// What a synthesis stage is estimated to cost, in microseconds on the machine of docs/performance.md
// (`BM_SynthesisStages`, medians over 200 switches at 15, 30 and 60 baseline keyframes, rounded up: a
// budget is a cap): what a SynthesisBudget charges. A fit's cost grows with the keyframes it fits against.
struct SynthesisStageCost {
  static constexpr double kDirectGenerator = 27.0;
  static constexpr double kAutoencoderGenerator = 14.0;
  static constexpr double kFitBase = 1.0, kFitPerKeyframe = 0.33;
  static constexpr double kEffortBase = 11.0, kEffortPerKeyframe = 0.4;
};

class EditSynthesis {
 public:
  EditSynthesis(std::shared_ptr<const ModelBundle> models, const EditSynthesisSettings& settings, const RuleFitMask& fitted = kFitEveryRule)
      : models_(std::move(models)), settings_(settings), fitted_(fitted), powell_(1, settings.powell) {
    genWs_ = models_->makeGeneratorWorkspace();
    baseline_.assign(static_cast<std::size_t>(settings.baselineCapacity) * kLmaFeatureCount, 0.0f);
    windows_.assign(static_cast<std::size_t>(settings.baselineCapacity), EffortWindow{});
    const auto& scale = models_->standardiser().scale();
    for (std::size_t j = 0; j < kLmaFeatureCount; ++j) sigma_[j] = scale[j];
  }

  // One baseline keyframe: its features and its effort window (the oldest is dropped when full).
  void recordBaseline(const LmaFeatureVector& features, const EffortWindow& window) {
    std::copy(features.begin(), features.end(), baseline_.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(next_) * kLmaFeatureCount));
    windows_[static_cast<std::size_t>(next_)] = window;
    next_ = (next_ + 1) % settings_.baselineCapacity;
    count_ = std::min(count_ + 1, settings_.baselineCapacity);
  }
  int baselineKeyframes() const { return count_; }

  // Asks for `pad`. Returns true when that starts (or queues) a synthesis, false when it is the target
  // already being synthesised, already queued, or `done` (the edit on screen, if any).
  bool request(const Pad& pad, const std::optional<Pad>& done) {
    if (status_ == SynthesisStatus::kInProgress) {
      if (samePad(current_, pad)) {
        queued_.reset();  // back to the one in progress: nothing after it
        return false;
      }
      if (queued_ && samePad(*queued_, pad)) return false;
      queued_ = pad;
      return true;
    }
    if (done && samePad(*done, pad)) return false;
    start(pad);
    return true;
  }
  // Drops what is in progress and queued.
  void cancel() {
    status_ = SynthesisStatus::kIdle;
    queued_.reset();
  }

  // Whether step() would do work: a synthesis in progress with enough baseline.
  bool stageDue() const { return status_ == SynthesisStatus::kInProgress && count_ >= settings_.minBaselineKeyframes; }

  // One stage. Returns the edit when this stage finished it (the next queued target, if any, starts).
  std::optional<SynthesizedEdit> step() {
    if (!stageDue()) return std::nullopt;
    if (stage_ == 0) {
      lastError_.clear();
      const Status st =
          settings_.generator == GeneratorMode::kDirect ? models_->generateDirect(current_, target_) : models_->generate(current_, target_, genWs_);
      if (!st) return fail(st.error().message);
      for (std::size_t j = 0; j < kLmaFeatureCount; ++j)
        if (!std::isfinite(target_[j]))
          return fail("synthesis: the generator gave a non-finite target for feature " + std::string(kLmaFeatureNames[j]));
      result_ = SynthesizedEdit{current_, kNeutralCoefficients, 1.0};
      if (advanceStage()) return std::nullopt;
      return finish();
    }
    const std::span<const float> rows(baseline_.data(), static_cast<std::size_t>(count_) * kLmaFeatureCount);
    if (stage_ < kEffortStage) {
      const auto k = static_cast<std::size_t>(stage_ - 1);
      const double c = fitRuleCoefficient(static_cast<RuleCoefficient>(k), rows, target_, sigma_, powell_);
      result_.coefficients[k] = std::isfinite(c) ? c : 1.0;
      if (advanceStage()) return std::nullopt;
    } else {
      const std::span<const EffortWindow> windows(windows_.data(), static_cast<std::size_t>(count_));
      double e = 1.0;
      auto objective = [&](std::span<const double> x) { return effortError(x[0], windows, target_, sigma_); };
      powell_.minimize(objective, std::span<double>(&e, 1));
      result_.effort = std::isfinite(e) ? std::clamp(e, kEffortMin, kEffortMax) : 1.0;
    }
    return finish();
  }

  // The estimated microseconds of the stage step() would run next (SynthesisStageCost).
  double nextStageCost() const {
    const double keyframes = count_;
    if (stage_ == 0)
      return settings_.generator == GeneratorMode::kDirect ? SynthesisStageCost::kDirectGenerator : SynthesisStageCost::kAutoencoderGenerator;
    if (stage_ < kEffortStage) return SynthesisStageCost::kFitBase + SynthesisStageCost::kFitPerKeyframe * keyframes;
    return SynthesisStageCost::kEffortBase + SynthesisStageCost::kEffortPerKeyframe * keyframes;
  }

  // Stages a synthesis takes: the generator, each fitted coefficient, the effort when it is fitted.
  int stageCount() const {
    int n = 1 + (settings_.fitEffort ? 1 : 0);
    for (bool f : fitted_) n += f ? 1 : 0;
    return n;
  }
  const RuleFitMask& fittedCoefficients() const { return fitted_; }

  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    // models_, settings_, fitted_ and sigma_ are the configuration's; powell_ and genWs_ are scratch that each
    // stage starts afresh.
    a(s.baseline_, s.windows_);
    a.bounded(s.next_, 0, s.settings_.baselineCapacity - 1, "the synthesis' baseline ring position is out of range");
    a.bounded(s.count_, 0, s.settings_.baselineCapacity, "the synthesis' baseline count is out of range");
    a.enumeration(s.status_, SynthesisStatus::kReady, "the synthesis status is out of range");
    a(s.current_, s.queued_);
    // A stage is the generator's, a fitted coefficient's or the effort's: a forged blob must not make it
    // fit a coefficient the mask leaves at 1.
    a.checked(
        s.stage_,
        [&](std::int64_t k) { return k == 0 || k == kEffortStage || (k > 0 && k < kEffortStage && s.fitted_[static_cast<std::size_t>(k - 1)]); },
        "the synthesis stage is out of range or a coefficient this configuration does not fit");
    a(s.target_, s.result_, s.lastError_);
  }
  SynthesisStatus status() const { return status_; }
  // Why the last synthesis failed (empty when it did not).
  const std::string& lastError() const { return lastError_; }
  const std::optional<Pad>& queued() const { return queued_; }
  const EditSynthesisSettings& settings() const { return settings_; }

 private:
  static bool samePad(const Pad& a, const Pad& b) { return a.p == b.p && a.a == b.a && a.d == b.d; }
  void start(const Pad& pad) {
    current_ = pad;
    stage_ = 0;
    status_ = SynthesisStatus::kInProgress;
  }
  static constexpr int kEffortStage = static_cast<int>(kRuleCoefficientCount) + 1;
  // To the next stage with work, past coefficients left at 1; false when none is left.
  bool advanceStage() {
    ++stage_;
    while (stage_ < kEffortStage && !fitted_[static_cast<std::size_t>(stage_ - 1)]) ++stage_;
    return stage_ < kEffortStage || settings_.fitEffort;
  }
  std::optional<SynthesizedEdit> finish() {
    status_ = SynthesisStatus::kReady;
    if (queued_) {
      start(*queued_);
      queued_.reset();
    }
    return result_;
  }
  std::optional<SynthesizedEdit> fail(std::string message) {
    lastError_ = std::move(message);
    status_ = SynthesisStatus::kIdle;
    if (queued_) {
      start(*queued_);
      queued_.reset();
    }
    return std::nullopt;
  }

  std::shared_ptr<const ModelBundle> models_;
  // What stageDue() reads, in the object's first cache line with the settings' first fields: a crowd
  // asks it of every character every frame.
  SynthesisStatus status_ = SynthesisStatus::kIdle;
  int next_ = 0, count_ = 0;
  EditSynthesisSettings settings_;
  RuleFitMask fitted_;
  PowellMinimizer powell_;
  ModelBundle::GeneratorWorkspace genWs_;
  std::vector<float> baseline_;        // ring of baselineCapacity x 25 raw features
  std::vector<EffortWindow> windows_;  // the same keyframes as the effort fit sees them
  std::array<double, kLmaFeatureCount> sigma_{};

  Pad current_{};
  std::optional<Pad> queued_;
  int stage_ = 0;
  LmaFeatureVector target_{};
  SynthesizedEdit result_;
  std::string lastError_;
};

}  // namespace eemc
