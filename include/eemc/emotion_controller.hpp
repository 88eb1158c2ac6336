#pragma once
// EmotionController<Skeleton>: the facade a game calls every frame. update() takes the baseline
// (unedited) pose and writes the edited one; classify() tells what the shown motion conveys;
// setTargetPAD() asks for an emotion at any time. Synthesis (generator + coefficient fit) is
// amortised across frames, one small stage per update(), so no frame ever waits for it; the previous
// edit stays on screen until the new one is ready, then the two blend over the transition time.
// After create() the per-frame path allocates nothing.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <eemc/body_ik_solver.hpp>
#include <eemc/effort_extension.hpp>
#include <eemc/emotion_labels.hpp>
#include <eemc/feature_context.hpp>
#include <eemc/foot_plant_filter.hpp>
#include <eemc/heading_frame.hpp>
#include <eemc/heuristic_rules.hpp>
#include <eemc/full_body_ik_solver.hpp>
#include <eemc/lma_feature_extractor.hpp>
#include <eemc/model_bundle.hpp>
#include <eemc/pad.hpp>
#include <eemc/pad_estimate.hpp>
#include <eemc/pose.hpp>
#include <eemc/powell_minimizer.hpp>
#include <eemc/result.hpp>
#include <eemc/rule_coefficients.hpp>
#include <eemc/skeleton_traits.hpp>

namespace eemc {

enum class GeneratorMode { kAutoencoder, kDirect };
// kBody: each part of the body solved where it is well posed (body_ik_solver.hpp), the default.
// kFullBody: one damped-least-squares solve over every joint toward all targets (the earlier solver).
enum class IkMethod { kBody, kFullBody };
enum class ClassificationStatus { kStopped, kInProgress, kFinished };
enum class SynthesisStatus { kIdle, kInProgress, kReady };

inline const char* toString(ClassificationStatus s) {
  return s == ClassificationStatus::kStopped ? "stopped" : s == ClassificationStatus::kInProgress ? "in progress" : "finished";
}
inline const char* toString(SynthesisStatus s) {
  return s == SynthesisStatus::kIdle ? "idle" : s == SynthesisStatus::kInProgress ? "in progress" : "ready";
}

struct ControllerSettings {
  double transitionSeconds = 0.5;  // blend time between edits (and into/out of an edit)
  double intensity = 1.0;          // [0, 1]; scales every rule's displacement and the neck pitch
  // Direct forests read better in the closed loop (docs/evaluation.md) and in the generation error
  // (models/REPORT.md); the SPEC §5 autoencoder path stays available.
  GeneratorMode generator = GeneratorMode::kDirect;
  // The effort extension (effort_extension.hpp): also scale arm, neck and pelvis-bob oscillation by a
  // coefficient fitted on the wrist and neck accelerations. Off = SPEC §7's posture rules only.
  bool effort = true;
  int baselineCapacity = 60;       // baseline keyframes kept for the coefficient fit (60 = the last 10 s)
  int minBaselineKeyframes = 6;    // synthesis waits for this much baseline (1 s)
  IkMethod ikMethod = IkMethod::kBody;
  BodyIkSettings bodyIk;
  FullBodyIkSettings ik;
  PowellSettings powell;
};

struct Classification {
  Pad live;                       // mean of the last 10 keyframe predictions
  NearestLabel nearest;           // closest emotion label to `live`
  ClassificationStatus status = ClassificationStatus::kStopped;  // finished once 10 keyframes are in
  std::int64_t keyframes = 0;
};

// What the controller did on the last frame, for tools and tests.
struct FrameReport {
  bool edited = false;      // IK ran (some edit had non-zero weight)
  double blend = 0.0;       // progress of the current transition, 0..1
  FullBodyIkReport ik;      // IkMethod::kFullBody
  BodyIkReport bodyIk;      // IkMethod::kBody
};

template <HumanoidSkeleton S>
class EmotionController {
 public:
  // `skeleton` must outlive the controller; `models` is shared (immutable) between characters.
  static Result<EmotionController> create(const S& skeleton, std::shared_ptr<const ModelBundle> models,
                                          ControllerSettings settings = {}) {
    if (!models) return makeError(ErrorCode::kInvalidArgument, "EmotionController: no model bundle");
    if (!models->hasGenerator()) return makeError(ErrorCode::kInvalidArgument, "EmotionController: the model bundle has no generator");
    if (settings.generator == GeneratorMode::kDirect && !models->hasDirectForests())
      return makeError(ErrorCode::kInvalidArgument, "EmotionController: direct generator requested but the bundle has no direct forests");
    if (!(settings.transitionSeconds >= 0.0) || !(settings.intensity >= 0.0 && settings.intensity <= 1.0) ||
        settings.baselineCapacity < 1 || settings.minBaselineKeyframes < 1 || settings.minBaselineKeyframes > settings.baselineCapacity)
      return makeError(ErrorCode::kInvalidArgument, "EmotionController: settings out of range (transition >= 0, intensity in [0, 1], "
                                                    "1 <= minBaselineKeyframes <= baselineCapacity)");
    auto ik = FullBodyIkSolver<S>::create(skeleton, settings.ik);
    if (!ik) return ik.error();
    auto bodyIk = BodyIkSolver<S>::create(skeleton, settings.bodyIk);
    if (!bodyIk) return bodyIk.error();
    const double L = bodyScaleOf(skeleton);
    auto baselineExtractor = LmaFeatureExtractor::create(L);
    if (!baselineExtractor) return baselineExtractor.error();

    EmotionController c(skeleton, std::move(models), settings, std::make_shared<const FullBodyIkSolver<S>>(std::move(ik).value()),
                        std::make_shared<const BodyIkSolver<S>>(std::move(bodyIk).value()), *baselineExtractor);
    return c;
  }

  // A fresh controller (no history, no target) for the same skeleton, models and settings that shares
  // this one's IK tables instead of building its own: a crowd of one rig then reads a single copy of
  // them every frame (the synthetic 1,000-character crowd ran 5 % faster; docs/performance.md).
  // Copies of a controller share them too.
  EmotionController sibling() const {
    LmaFeatureExtractor extractor = baselineExtractor_;
    extractor.reset();
    return EmotionController(*skeleton_, models_, settings_, ik_, bodyIk_, extractor);
  }

  // One frame. `translations`/`rotations` are the baseline pose (local, skeleton units); the edited
  // pose is written to the out spans (which may alias the inputs). On bad input (NaN, wrong size,
  // dt <= 0) nothing changes, the last good edited pose is written, and the error says why.
  Status update(std::span<const Vec3> translations, std::span<const Quat> rotations, double dt,
                std::span<Vec3> outTranslations, std::span<Quat> outRotations) {
    using T = SkeletonTraits<S>;
    const int n = T::jointCount(*skeleton_);
    if (static_cast<int>(outTranslations.size()) != n || static_cast<int>(outRotations.size()) != n)
      return makeError(ErrorCode::kInvalidArgument, "EmotionController::update: output spans must have one entry per joint");
    auto rejectWithLastGood = [&](Error e) {
      if (haveGood_) {
        std::copy(edited_.translations.begin(), edited_.translations.end(), outTranslations.begin());
        std::copy(edited_.rotations.begin(), edited_.rotations.end(), outRotations.begin());
      }
      return Status(std::move(e));
    };
    if (auto st = validatePose(*skeleton_, translations, rotations); !st) return rejectWithLastGood(st.error());
    if (haveGood_ && !(dt > 0.0 && dt <= kLmaMaxStep))
      return rejectWithLastGood(makeError(ErrorCode::kInvalidArgument, "EmotionController::update: dt must be in (0, 1/6] s, got " + std::to_string(dt)));
    const double step = haveGood_ ? dt : 0.0;

    // Baseline: FK, roles, heading frame, features (recorded for the fit) and classification.
    std::copy(translations.begin(), translations.end(), edited_.translations.begin());
    std::copy(rotations.begin(), rotations.end(), edited_.rotations.begin());
    forwardKinematics(*skeleton_, edited_, worldPos_, worldRot_);
    canonicalRolePositions(*skeleton_, worldPos_, baselineRoles_);
    computeHeadingFrame(baselineRoles_[index(Role::kPelvis)], baselineRoles_[index(Role::kLeftHip)],
                        baselineRoles_[index(Role::kRightHip)], heading_, &heading_);
    for (std::size_t r = 0; r < kRoleCount; ++r) localRoles_[r] = heading_.toLocal(baselineRoles_[r]);
    effortTracker_.update(localRoles_, baselineRoles_[index(Role::kPelvis)].y, step);
    std::array<Vec3, 3> effectorPos, effectorShift;
    for (std::size_t i = 0; i < 3; ++i) {
      const std::size_t e = i < 2 ? i : 4;  // l_wrist, r_wrist, neck in kEffortRoles
      effectorPos[i] = baselineRoles_[index(kEffortRoles[e])];
      effectorShift[i] = effortTracker_.worldShiftPerUnit(e, heading_);
    }
    if (baselineExtractor_.sampleCount() == 0) effortRecorder_.start(effectorPos, effectorShift);
    if (auto k = baselineExtractor_.push(baselineRoles_, step); k.ok() && *k) {
      const LmaKeyframe& kf = baselineExtractor_.keyframe();
      recordBaseline(kf.features, effortRecorder_.close(effectorPos, effectorShift, kf.tEnd - kf.tStart, baselineExtractor_.bodyScale()));
      baselineContext_.add(kf.features);
      const Pad pad = models_->classify(kf.features, baselineContext_.mean());
      baselineLive_.add(pad);
      baselineFinal_.add(pad);
    }

    advanceSynthesis();
    transitionElapsed_ += step;
    report_ = FrameReport{};
    report_.blend = transitionBlend();
    applyEdit(step);

    // Classify what is shown.
    forwardKinematics(*skeleton_, edited_, worldPos_, worldRot_);
    canonicalRolePositions(*skeleton_, worldPos_, shownRoles_);
    if (auto k = shownExtractor_.push(shownRoles_, step); k.ok() && *k) {
      const LmaFeatureVector& features = shownExtractor_.keyframe().features;
      shownContext_.add(features);
      const Pad pad = models_->classify(features, shownContext_.mean());
      shownLive_.add(pad);
      shownFinal_.add(pad);
    }
    std::copy(edited_.translations.begin(), edited_.translations.end(), outTranslations.begin());
    std::copy(edited_.rotations.begin(), edited_.rotations.end(), outRotations.begin());
    haveGood_ = true;
    return {};
  }

  Status update(const Pose& baseline, double dt, Pose& edited) {
    if (edited.jointCount() != SkeletonTraits<S>::jointCount(*skeleton_))
      return makeError(ErrorCode::kInvalidArgument, "EmotionController::update: edited pose has the wrong joint count");
    return update(baseline.translations, baseline.rotations, dt, edited.translations, edited.rotations);
  }

  // Any frame, any number of times; the latest request wins. PAD axes must be finite, in [-1, 1].
  Status setTargetPAD(float p, float a, float d) { return setTargetPAD(Pad{p, a, d}); }
  Status setTargetPAD(const Pad& pad) {
    if (!isValidPad(pad))
      return makeError(ErrorCode::kInvalidArgument, "setTargetPAD: every axis must be a finite number in [-1, 1], got (" +
                                                        std::to_string(pad.p) + ", " + std::to_string(pad.a) + ", " + std::to_string(pad.d) + ")");
    request_ = pad;
    stage_ = 0;
    synthesis_ = SynthesisStatus::kInProgress;
    return {};
  }
  // Back to the baseline, blended over the transition time.
  void clearTarget() {
    request_.reset();
    synthesis_ = SynthesisStatus::kIdle;
    beginTransition(EditState{});
  }
  Status setIntensity(double intensity) {
    if (!(intensity >= 0.0 && intensity <= 1.0)) return makeError(ErrorCode::kInvalidArgument, "setIntensity: must be in [0, 1]");
    settings_.intensity = intensity;
    return {};
  }
  // Level of detail for crowds: at most n IK iterations per frame, n in [1, settings().ik.maxIterations]
  // (the cap it starts with). Fewer iterations leave the rule targets less well met (docs/performance.md
  // measures what 10 instead of 20 costs); poses equal those of a controller created with that cap.
  // Allocation-free, any frame. Copies keep it; a sibling() starts at the full cap.
  Status setIkIterationLimit(int n) {
    if (!(n >= 1 && n <= settings_.ik.maxIterations))
      return makeError(ErrorCode::kInvalidArgument, "setIkIterationLimit: must be in [1, " + std::to_string(settings_.ik.maxIterations) +
                                                        "] (the controller's FullBodyIkSettings::maxIterations), got " + std::to_string(n));
    ikIterationLimit_ = n;
    return {};
  }
  int ikIterationLimit() const { return ikIterationLimit_; }
  Status setTransitionTime(double seconds) {
    if (!(seconds >= 0.0) || !std::isfinite(seconds)) return makeError(ErrorCode::kInvalidArgument, "setTransitionTime: must be >= 0 s");
    settings_.transitionSeconds = seconds;
    return {};
  }

  // Runs any pending synthesis to completion now. For offline tools; a game lets update() do it.
  Status finishSynthesis() {
    while (synthesis_ == SynthesisStatus::kInProgress) {
      if (baselineCount_ < settings_.minBaselineKeyframes)
        return makeError(ErrorCode::kInvalidArgument, "finishSynthesis: only " + std::to_string(baselineCount_) +
                                                          " baseline keyframes recorded; need " + std::to_string(settings_.minBaselineKeyframes));
      advanceSynthesis();
    }
    return lastSynthesisError_.empty() ? Status{} : Status(makeError(ErrorCode::kInvalidArgument, lastSynthesisError_));
  }
  // Jumps to the end of the current transition (offline edits start fully applied).
  void completeTransition() { transitionElapsed_ = settings_.transitionSeconds; }
  // Starts a new motion stream (e.g. the clip loops): resets extractors and classification, keeps
  // the recorded baseline features, the edit, the target and the effort's running means.
  void resetStream() {
    baselineExtractor_.reset();
    shownExtractor_.reset();
    baselineContext_.reset();
    shownContext_.reset();
    baselineLive_.reset();
    baselineFinal_.reset();
    shownLive_.reset();
    shownFinal_.reset();
    plant_.reset();
    bodyIkContext_.reset();
    haveGood_ = false;
  }

  Classification classify() const { return classification(shownLive_); }
  Classification classifyBaseline() const { return classification(baselineLive_); }
  Pad clipFinal() const { return shownFinal_.value(); }
  Pad baselineClipFinal() const { return baselineFinal_.value(); }
  SynthesisStatus synthesisStatus() const { return synthesis_; }
  std::optional<Pad> target() const { return request_; }
  // Coefficients of the edit being shown (or blended toward); all 1 when none.
  const RuleCoefficients& coefficients() const { return to_.coefficients; }
  double effort() const { return to_.effort; }
  const ControllerSettings& settings() const { return settings_; }
  const FrameReport& lastFrame() const { return report_; }
  const FullBodyIkSolver<S>& ikSolver() const { return *ik_; }
  int baselineKeyframes() const { return baselineCount_; }

 private:
  struct EditState {
    bool active = false;
    RuleCoefficients coefficients = kNeutralCoefficients;
    double effort = 1.0;
    Pad pad;
  };
  struct Fading {
    EditState state;
    double weight = 0.0;  // share of the mix when the current transition started
  };
  static constexpr std::size_t kMaxFading = 3;

  EmotionController(const S& skeleton, std::shared_ptr<const ModelBundle> models, const ControllerSettings& settings,
                    std::shared_ptr<const FullBodyIkSolver<S>> ik, std::shared_ptr<const BodyIkSolver<S>> bodyIk,
                    const LmaFeatureExtractor& extractor)
      : skeleton_(&skeleton), models_(std::move(models)), settings_(settings), ik_(std::move(ik)), bodyIk_(std::move(bodyIk)),
        baselineExtractor_(extractor), shownExtractor_(extractor), baselineContext_(models_->classifierContextWindows()),
        shownContext_(models_->classifierContextWindows()), powell_(1, settings.powell) {
    const int n = SkeletonTraits<S>::jointCount(skeleton);
    edited_ = Pose(n);
    worldPos_.resize(n);
    worldRot_.resize(n);
    ikWs_.prepare(*ik_);
    bodyIkContext_.prepare(*bodyIk_);
    genWs_ = models_->makeGeneratorWorkspace();
    baseline_.assign(static_cast<std::size_t>(settings.baselineCapacity) * kLmaFeatureCount, 0.0f);
    effortWindows_.assign(static_cast<std::size_t>(settings.baselineCapacity), EffortWindow{});
    const auto& scale = models_->standardiser().scale();
    for (std::size_t j = 0; j < kLmaFeatureCount; ++j) sigma_[j] = scale[j];
    transitionElapsed_ = settings.transitionSeconds;
    ikIterationLimit_ = settings.ik.maxIterations;
  }

  Classification classification(const LivePadEstimate& live) const {
    Classification c;
    c.keyframes = static_cast<std::int64_t>(live.count());
    c.live = live.value();
    c.nearest = nearestEmotionLabel(c.live);
    c.status = live.count() == 0 ? ClassificationStatus::kStopped
                                 : (live.count() < LivePadEstimate::kWindow ? ClassificationStatus::kInProgress : ClassificationStatus::kFinished);
    return c;
  }

  void recordBaseline(const LmaFeatureVector& f, const EffortWindow& w) {
    std::copy(f.begin(), f.end(), baseline_.begin() + static_cast<std::ptrdiff_t>(baselineNext_ * kLmaFeatureCount));
    effortWindows_[static_cast<std::size_t>(baselineNext_)] = w;
    baselineNext_ = (baselineNext_ + 1) % settings_.baselineCapacity;
    baselineCount_ = std::min(baselineCount_ + 1, settings_.baselineCapacity);
  }

  // One stage per call: 0 = generate target features, 1..7 = fit one coefficient, 8 = fit the
  // effort (when enabled), then commit.
  void advanceSynthesis() {
    if (synthesis_ != SynthesisStatus::kInProgress || baselineCount_ < settings_.minBaselineKeyframes) return;
    if (stage_ == 0) {
      lastSynthesisError_.clear();
      const Status st = settings_.generator == GeneratorMode::kDirect ? models_->generateDirect(*request_, targetFeatures_)
                                                                       : models_->generate(*request_, targetFeatures_, genWs_);
      if (!st) {
        lastSynthesisError_ = st.error().message;
        synthesis_ = SynthesisStatus::kIdle;
        return;
      }
      pending_ = EditState{true, kNeutralCoefficients, 1.0, *request_};
      ++stage_;
      return;
    }
    constexpr int kEffortStage = static_cast<int>(kRuleCoefficientCount) + 1;
    if (stage_ < kEffortStage) {
      const std::size_t k = static_cast<std::size_t>(stage_ - 1);
      const std::span<const float> rows(baseline_.data(), static_cast<std::size_t>(baselineCount_) * kLmaFeatureCount);
      double c = 1.0;
      const auto kind = static_cast<RuleCoefficient>(k);
      auto objective = [&](std::span<const double> x) { return ruleCoefficientError(x[0], kind, rows, targetFeatures_, sigma_); };
      powell_.minimize(objective, std::span<double>(&c, 1));
      pending_.coefficients[k] = std::isfinite(c) ? c : 1.0;
      if (++stage_ < kEffortStage || settings_.effort) return;
    } else {
      const std::span<const EffortWindow> windows(effortWindows_.data(), static_cast<std::size_t>(baselineCount_));
      double e = 1.0;
      auto objective = [&](std::span<const double> x) { return effortError(x[0], windows, targetFeatures_, sigma_); };
      powell_.minimize(objective, std::span<double>(&e, 1));
      pending_.effort = std::isfinite(e) ? std::clamp(e, kEffortMin, kEffortMax) : 1.0;
    }
    beginTransition(pending_);
    synthesis_ = SynthesisStatus::kReady;
  }

  double transitionBlend() const {
    if (settings_.transitionSeconds <= 0.0) return 1.0;
    const double x = std::clamp(transitionElapsed_ / settings_.transitionSeconds, 0.0, 1.0);
    return x * x * (3.0 - 2.0 * x);  // smoothstep: no velocity jump at either end
  }

  // A new transition starts from exactly what is on screen: the current mixture (previous edits
  // fading out, the current one fading in) is frozen as the new "from" set, so nothing pops even
  // when requests arrive faster than the transition time. At most kMaxFading edits are kept; the
  // faintest is dropped (its weight is below 1/kMaxFading of the mix by then).
  void beginTransition(const EditState& next) {
    const double b = transitionBlend();
    std::array<Fading, kMaxFading + 1> merged{};
    std::size_t m = 0;
    for (std::size_t i = 0; i < fadingCount_; ++i) merged[m++] = {fading_[i].state, fading_[i].weight * (1.0 - b)};
    if (to_.active) merged[m++] = {to_, b};
    for (std::size_t i = 1; i < m; ++i)  // strongest first; at most four entries
      for (std::size_t k = i; k > 0 && merged[k].weight > merged[k - 1].weight; --k) std::swap(merged[k], merged[k - 1]);
    fadingCount_ = 0;
    for (std::size_t i = 0; i < m && fadingCount_ < kMaxFading; ++i)
      if (merged[i].weight > 1e-9) fading_[fadingCount_++] = merged[i];
    to_ = next;
    transitionElapsed_ = 0.0;
  }

  void applyEdit(double step) {
    const double b = report_.blend;
    const double s = ik_->bodyFactor();
    const Role ankles[2] = {Role::kLeftAnkle, Role::kRightAnkle};
    double total = 0.0;
    for (std::size_t i = 0; i < fadingCount_; ++i) total += fading_[i].weight * (1.0 - b);
    if (to_.active) total += b;
    if (total * settings_.intensity <= 0.0) {  // edited_ already holds the baseline pose
      for (int side = 0; side < 2; ++side) plant_.filter(side, baselineRoles_[index(ankles[side])], Vec3(0.0), step, s);
      bodyIkContext_.recordUnsolved(edited_.rotations);
      return;
    }
    const RuleTargets none = baselineTargets();
    RuleTargets blended = none;
    double pitchSum = 0.0;
    auto accumulate = [&](const EditState& e, double w) {
      if (w <= 0.0) return;
      const RuleTargets t = applyHeuristicRules(withEffort(e.effort), e.coefficients, e.pad, s);
      blended.pelvis += w * (t.pelvis - none.pelvis);
      blended.neck += w * (t.neck - none.neck);
      for (int side = 0; side < 2; ++side) {
        blended.wrist[side] += w * (t.wrist[side] - none.wrist[side]);
        blended.elbow[side] += w * (t.elbow[side] - none.elbow[side]);
        blended.ankle[side] += w * (t.ankle[side] - none.ankle[side]);
      }
      pitchSum += w * t.neckPitch;
    };
    const double k = settings_.intensity;
    for (std::size_t i = 0; i < fadingCount_; ++i) accumulate(fading_[i].state, k * fading_[i].weight * (1.0 - b));
    if (to_.active) accumulate(to_, k * b);
    const double weight = k * total;
    FullBodyIkTargets targets;
    targets.pelvis = heading_.toWorld(blended.pelvis);
    // The filter latches the mix's offset per unit of edit weight, and the weight of this frame scales
    // it back: a foot planted while an edit fades in or out follows the fade (a few millimetres per
    // frame) instead of jumping when the weight reaches 0.
    Vec3 ankleTargets[2];
    for (int side = 0; side < 2; ++side) {
      const Vec3& ankle = baselineRoles_[index(ankles[side])];
      const Vec3 offset = heading_.directionToWorld(blended.ankle[side] - none.ankle[side]) / weight;
      ankleTargets[side] = ankle + weight * plant_.filter(side, ankle, offset, step, s);
    }
    targets.positions = {heading_.toWorld(blended.neck),     heading_.toWorld(blended.wrist[0]), heading_.toWorld(blended.wrist[1]),
                         heading_.toWorld(blended.elbow[0]), heading_.toWorld(blended.elbow[1]), ankleTargets[0],
                         ankleTargets[1]};
    if (settings_.ikMethod == IkMethod::kBody) {
      BodyIkTargets body;
      body.pelvis = targets.pelvis;
      body.neck = targets.positions[0];
      for (int side = 0; side < 2; ++side) {
        body.wrist[side] = targets.positions[1 + side];
        body.elbow[side] = targets.positions[3 + side];
        body.ankle[side] = ankleTargets[side];
      }
      body.neckPitch = pitchSum / weight;
      body.neckPitchWeight = std::min(1.0, weight);
      body.weight = std::min(1.0, weight);
      report_.bodyIk = bodyIk_->solve(edited_.translations, edited_.rotations, body, heading_, step, bodyIkContext_);
      report_.edited = true;
      return;
    }
    report_.ik = ik_->solve(*skeleton_, edited_.translations, edited_.rotations, targets, heading_, ikWs_, ikIterationLimit_);
    ik_->setNeckPitch(edited_.rotations, heading_, pitchSum / weight, std::min(1.0, weight));
    report_.edited = true;
  }

  // The baseline roles with arm and neck oscillation and the pelvis bob scaled by `effort`.
  PerRole<Vec3> withEffort(double effort) const {
    PerRole<Vec3> roles = localRoles_;
    if (effort == 1.0) return roles;
    const double d = effort - 1.0;
    const Vec3 bob(0.0, d * effortTracker_.bob(), 0.0);
    roles[index(Role::kPelvis)] += bob;
    for (std::size_t i = 0; i < kEffortRoles.size(); ++i) roles[index(kEffortRoles[i])] += d * effortTracker_.oscillation(i) + bob;
    return roles;
  }

  RuleTargets baselineTargets() const {
    RuleTargets t;
    t.pelvis = localRoles_[index(Role::kPelvis)];
    t.neck = localRoles_[index(Role::kNeck)];
    t.wrist[0] = localRoles_[index(Role::kLeftWrist)];
    t.wrist[1] = localRoles_[index(Role::kRightWrist)];
    t.elbow[0] = localRoles_[index(Role::kLeftElbow)];
    t.elbow[1] = localRoles_[index(Role::kRightElbow)];
    t.ankle[0] = localRoles_[index(Role::kLeftAnkle)];
    t.ankle[1] = localRoles_[index(Role::kRightAnkle)];
    return t;
  }

  const S* skeleton_;
  std::shared_ptr<const ModelBundle> models_;
  ControllerSettings settings_;
  std::shared_ptr<const FullBodyIkSolver<S>> ik_;  // immutable; shared by copies and siblings
  std::shared_ptr<const BodyIkSolver<S>> bodyIk_;  // immutable; shared by copies and siblings
  BodyIkContext bodyIkContext_;
  int ikIterationLimit_ = 0;  // setIkIterationLimit(); starts at settings_.ik.maxIterations
  FullBodyIkWorkspace ikWs_;
  ModelBundle::GeneratorWorkspace genWs_;
  LmaFeatureExtractor baselineExtractor_, shownExtractor_;
  FeatureContext baselineContext_, shownContext_;
  LivePadEstimate baselineLive_, shownLive_;
  ClipFinalPad baselineFinal_, shownFinal_;
  PowellMinimizer powell_;

  Pose edited_;
  std::vector<Vec3> worldPos_;
  std::vector<Quat> worldRot_;
  PerRole<Vec3> baselineRoles_{}, shownRoles_{}, localRoles_{};
  HeadingFrame heading_;
  bool haveGood_ = false;

  std::vector<float> baseline_;  // ring of baselineCapacity x 25 raw features
  std::vector<EffortWindow> effortWindows_;  // the same keyframes as the effort fit sees them
  EffortTracker effortTracker_;
  EffortWindowRecorder effortRecorder_;
  FootPlantFilter plant_;
  int baselineNext_ = 0, baselineCount_ = 0;
  std::array<double, kLmaFeatureCount> sigma_{};

  std::optional<Pad> request_;
  SynthesisStatus synthesis_ = SynthesisStatus::kIdle;
  int stage_ = 0;
  LmaFeatureVector targetFeatures_{};
  EditState pending_, to_;
  std::array<Fading, kMaxFading> fading_{};
  std::size_t fadingCount_ = 0;
  double transitionElapsed_ = 0.0;
  std::string lastSynthesisError_;
  FrameReport report_;
};

}  // namespace eemc
