#pragma once
// EmotionController<Skeleton>: the facade a game calls every frame. update() takes the baseline
// (unedited) pose and writes the edited one; classify() tells what the shown motion conveys;
// setTargetPAD() asks for an emotion at any time. Each frame it
//   1. classifies the baseline (StreamClassifier) and records its features for the fit;
//   2. advances synthesis by one stage (EditSynthesis: generator, then one coefficient per frame), so
//      no frame ever waits for it;
//   3. blends the edits on screen (EditBlend: the previous edit stays until the new one is ready, then
//      the two cross-fade over the transition time);
//   4. turns the blended posture rules into targets and solves them (BodyIkSolver);
//   5. classifies what it shows (a second StreamClassifier).
// After create() the per-frame path allocates nothing. A character far from the camera may run at a
// lower level of detail (DetailLevel, setDetailLevel()).
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include <eemc/analysis/gait_phase.hpp>
#include <eemc/analysis/lma_feature_extractor.hpp>
#include <eemc/analysis/stream_classifier.hpp>
#include <eemc/core/engine_pose.hpp>
#include <eemc/core/heading_frame.hpp>
#include <eemc/core/impl/number_text.hpp>
#include <eemc/core/pad.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/core/powell_minimizer.hpp>
#include <eemc/core/result.hpp>
#include <eemc/core/right_handed_view.hpp>
#include <eemc/core/skeleton_traits.hpp>
#include <eemc/core/state_archive.hpp>
#include <eemc/edit/effort_extension.hpp>
#include <eemc/edit/expression_pass.hpp>
#include <eemc/edit/expression_rig.hpp>
#include <eemc/edit/foot_plant_filter.hpp>
#include <eemc/edit/heuristic_rules.hpp>
#include <eemc/edit/rule_coefficients.hpp>
#include <eemc/ik/body_ik_solver.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/models/expression_layer.hpp>
#include <eemc/models/model_bundle.hpp>
#include <eemc/synthesis/edit_blend.hpp>
#include <eemc/synthesis/edit_synthesis.hpp>
#include <eemc/synthesis/synthesis_budget.hpp>

namespace eemc {

// Baseline keyframes kept for the fit at most (an hour of motion): a setting beyond this is an error,
// not an allocation that fails.
inline constexpr int kMaxBaselineKeyframes = 6 * 3600;
// The longest transition between edits: beyond a minute an edit would never be seen to arrive.
inline constexpr double kMaxTransitionSeconds = 60.0;

// How much of the pipeline a character runs per frame (docs/engine-integration.md, "Levels of
// detail"); any frame, without a pop.
//   kFull:   every step above.
//   kMiddle: no classification of the shown motion (step 5: classify() keeps its last reading), the
//            spine's IK at one iteration per frame, and beside the expression layer no rules (they
//            fade out over kDetailFadeSeconds) and no record of the baseline for the fit once it has
//            its minimum (unless classifyBaseline; it resumes at kFull).
//   kFar:    kMiddle's pipeline every kFarRefreshFrames frames only (a solve advances by all the time
//            since the last, so fades and the gait phase keep real time); the frames between follow
//            the gait phase on the frame's own pose (sampled every kFarPhaseFrames frames) and show on
//            it the edit cached by phase (each moved joint's change of the baseline, in kFarPhaseBins
//            bins that every solve writes). While the cache does not hold the edit shown (the rules
//            fading, an edit blending, the bins refilling) kFar solves every frame. Synthesis runs a
//            stage per frame.
enum class DetailLevel : std::uint8_t { kFull, kMiddle, kFar };
inline const char* toString(DetailLevel level) { return level == DetailLevel::kFull ? "full" : level == DetailLevel::kMiddle ? "middle" : "far"; }

// What update() writes (docs/engine-integration.md, "Additive output").
//   kPose:  the edited pose itself.
//   kDelta: each joint's change of the input, for an engine to layer on its own pose graph: rotation
//           delta d and translation delta e such that the edited joint is (d * input rotation,
//           input translation + e), the delta on the left in the parent's frame (Unreal's local-space
//           additive convention).
enum class PoseOutput : std::uint8_t { kPose, kDelta };
inline const char* toString(PoseOutput output) { return output == PoseOutput::kPose ? "pose" : "delta"; }

// Grouped by stage: what a game tunes first sits at the top; each stage's own settings (and solver
// internals, with defaults a game need not touch) are in their structs.
struct ControllerSettings {
  double transitionSeconds = 0.5;  // blend time between edits (and into/out of an edit)
  double intensity = 1.0;          // [0, 1]; scales every rule's displacement and the neck pitch
  // Also classify the baseline (baselineClassification(), baselineClipFinal()): what the input motion
  // reads as, for tools that compare before and after. Off, the baseline's features are still recorded
  // for the fit, its readings stay "stopped", and a frame costs about a sixth less.
  bool classifyBaseline = false;
  // A crowd's shared cap on synthesis work per frame (synthesis_budget.hpp); it must outlive the
  // controllers that use it. None: each controller runs one stage per update() while it has one due.
  SynthesisBudget* synthesisBudget = nullptr;
  ExpressionSettings expression;    // the expression layer and its share of the edit (expression_pass.hpp)
  EditSynthesisSettings synthesis;  // generator, effort fit, baseline kept for the fit, Powell (edit_synthesis.hpp)
  BodyIkSettings ik;                // the body solver (body_ik_solver.hpp)
};

// What the controller did on the last frame, for tools and tests.
struct FrameReport {
  bool edited = false;             // the IK ran (some edit had non-zero weight)
  double blend = 0.0;              // progress of the current transition, 0..1
  bool held = false;               // dt was 0 (a pause): nothing advanced, the last edited pose was shown again
  double timeStep = 0.0;           // seconds the controller advanced: dt, or kMaxFrameStep for a longer hitch
  bool synthesisDeferred = false;  // a synthesis stage was due, but the crowd's budget for the frame was spent
  bool layered = false;            // a far frame between refreshes: the cached edit on this frame's baseline, nothing solved
  BodyIkReport ik;

  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.edited, s.blend, s.held, s.timeStep, s.synthesisDeferred, s.layered, s.ik);
  }
};

template <HumanoidSkeleton S>
class EmotionController {
 public:
  // What the controller works on: the rig itself, or, when its traits declare a handedness, the rig
  // seen right-handed (right_handed_view.hpp; a left-handed rig's poses are mirrored in and out).
  using Rig = typename RightHandedRig<S>::View;

  // The longest step a frame advances the controller by (see update()).
  static constexpr double kMaxFrameStep = kLmaMaxStep;
  // Longer dt are refused as garbage rather than clamped: no game frame lasts an hour.
  static constexpr double kMaxHitchSeconds = 3600.0;
  // `skeleton` must outlive the controller; `models` is shared (immutable) between characters.
  static Result<EmotionController> create(const S& skeleton, std::shared_ptr<const ModelBundle> models, ControllerSettings settings = {});
  // The controller keeps a pointer to the skeleton: a temporary would dangle, so it does not compile.
  static Result<EmotionController> create(const S&& skeleton, std::shared_ptr<const ModelBundle> models, ControllerSettings settings = {}) = delete;

  // Each field in its range; the error names the first that is not.
  static Status validate(const ControllerSettings& s);

  // A fresh controller (no history, no target) for the same skeleton, models and settings that shares
  // this one's IK tables instead of building its own: a crowd of one rig then reads a single copy of
  // them every frame. Copies of a controller share them too.
  // (A moved-from controller's sibling is moved-from too.)
  EmotionController sibling() const {
    if (movedFrom()) return *this;
    return EmotionController(*skeleton_, models_, settings_, ik_, expression_.rig(), baseline_.extractor(), identity_);
  }

  // A moved-from controller (`b = std::move(a)` leaves `a` so) holds no models or solvers: until a
  // controller is assigned to it, every Status call on it returns an error that says so, the void ones
  // do nothing and its readings (classify(), clipFinal(), ...) are empty. ikSolver() alone must not be
  // called on it (asserted).
  bool movedFrom() const noexcept { return !ik_; }

  // One frame. `translations`/`rotations` are the baseline pose (local, skeleton units); the edited
  // pose is written to the out spans (which may alias the inputs). The time step, as a game has it:
  //   * dt = 0 is a pause: nothing advances (features, synthesis, transitions, IK history) and the last
  //     edited pose is written again (FrameReport::held), whatever pose is passed;
  //   * dt in [1e-5, 1/6] s is a normal frame;
  //   * a hitch longer than 1/6 s counts as 1/6 s (FrameReport::timeStep): the features then see one
  //     slow moment instead of a jump, and transitions slow down for that frame only.
  // On bad input (NaN, wrong size, a negative, infinite or sub-10-microsecond dt, a rotation off unit
  // length) nothing changes, the last good edited pose is written, and the error says why.
  Status update(std::span<const Vec3> translations, std::span<const Quat> rotations, double dt, std::span<Vec3> outTranslations,
                std::span<Quat> outRotations);

  // The same frame on the engine's own pose storage (core/engine_pose.hpp): `in` read and `out` written
  // joint by joint in the controller's own conversion pass (they may be views of one buffer), so the
  // game makes no copy of its own. Validation, errors and every level of detail as above.
  template <PoseReader In, class Out>
  requires PoseWriter<std::remove_cvref_t<Out>> Status update(const In& in, double dt, Out&& out);
  // Spans of the engine's own transforms, where the traits declare them (DeclaresLocalTransform).
  using LocalTransform = typename detail::LocalTransformOf<S>::type;
  Status update(std::span<const LocalTransform> in, double dt, std::span<LocalTransform> out) requires DeclaresLocalTransform<S> {
    return update(TransformPoseReader<S>{in}, dt, TransformPoseWriter<S>{out});
  }

  Status update(const Pose& baseline, double dt, Pose& edited) {
    if (movedFrom())
      return makeError(ErrorCode::kInvalidArgument, "EmotionController::update: this controller was moved from (assign it one made by create())");
    if (edited.jointCount() != SkeletonTraits<S>::jointCount(*skeleton_))
      return makeError(ErrorCode::kInvalidArgument, "EmotionController::update: edited pose has the wrong joint count");
    return update(baseline.translations, baseline.rotations, dt, edited.translations, edited.rotations);
  }

  // What update() writes from the next frame on: the pose, or its delta over the input (PoseOutput).
  // Configuration, not state: copies keep it, a sibling() and a restored state do not change it.
  Status setPoseOutput(PoseOutput output) {
    if (movedFrom())
      return makeError(ErrorCode::kInvalidArgument,
                       "EmotionController::setPoseOutput: this controller was moved from (assign it one made by create())");
    if (static_cast<unsigned>(output) > static_cast<unsigned>(PoseOutput::kDelta))
      return makeError(ErrorCode::kInvalidArgument, "setPoseOutput: not a PoseOutput");
    output_ = output;
    return {};
  }
  PoseOutput poseOutput() const { return output_; }
  // How much of the edit each joint shows: one weight per joint, finite and in [0, 1]; 0 writes the
  // input's joint as it is, 1 the edited one, between them the local rotation slerped and the local
  // translation mixed. A mask is local: a joint's world place also follows its parents, so a weight 1
  // under a masked parent still moves with the input's parent, and a weight 0 under an edited one
  // rides on the edit. It shapes only what update() writes (the pose and the delta alike): classify()
  // reads the whole edit, and the controller's own state is the same with or without it. Configuration,
  // not state: copies keep it, a sibling() starts without one, a restored state leaves it as set. The
  // first call allocates; later ones, any frame, do not. On bad input nothing changes and the error
  // names the joint.
  Status setJointWeights(std::span<const float> weights);
  void clearJointWeights() { weights_.clear(); }                    // every joint fully edited again (keeps the storage)
  std::span<const float> jointWeights() const { return weights_; }  // empty: none set

  // Any frame, any number of times; the latest request wins. Asking again for the target already being
  // synthesised or shown changes nothing; a new target while one is being synthesised is synthesised
  // next. PAD axes must be finite, in [-1, 1].
  Status setTargetPAD(float p, float a, float d) { return setTargetPAD(Pad{p, a, d}); }
  Status setTargetPAD(const Pad& pad);
  // Back to the baseline, blended over the transition time.
  void clearTarget() {
    if (movedFrom()) return;
    request_.reset();
    synthesis_.cancel();
    blend_.begin(std::nullopt);
  }
  Status setIntensity(double intensity) {
    if (movedFrom())
      return makeError(ErrorCode::kInvalidArgument,
                       "EmotionController::setIntensity: this controller was moved from (assign it one made by create())");
    if (!(intensity >= 0.0 && intensity <= 1.0)) return makeError(ErrorCode::kInvalidArgument, "setIntensity: must be in [0, 1]");
    settings_.intensity = intensity;
    return {};
  }
  // Level of detail for a crowd: at most n iterations of the spine's IK per frame, n in [1,
  // settings().ik.spine.maxIterations] (the limit a controller starts with). Poses equal those of a
  // controller created with ik.spine.maxIterations = n; siblings share one solver and still differ.
  // Any frame, allocation-free. Copies keep it; a sibling() starts without it.
  Status setIkIterationLimit(int n) {
    if (movedFrom())
      return makeError(ErrorCode::kInvalidArgument,
                       "EmotionController::setIkIterationLimit: this controller was moved from (assign it one made by create())");
    if (!(n >= 1 && n <= settings_.ik.spine.maxIterations))
      return makeError(ErrorCode::kInvalidArgument, "setIkIterationLimit: must be in [1, " + std::to_string(settings_.ik.spine.maxIterations) +
                                                        "] (ControllerSettings::ik.spine.maxIterations), got " + std::to_string(n));
    ikContext_.spineIterationLimit = n;
    return {};
  }
  int ikIterationLimit() const { return ikContext_.spineIterationLimit > 0 ? ikContext_.spineIterationLimit : settings_.ik.spine.maxIterations; }

  // Frames between a far character's refreshes (DetailLevel::kFar), and the gait-phase bins of its
  // cached edit.
  static constexpr int kFarRefreshFrames = 128;
  static constexpr int kFarPhaseBins = 16;
  // Far frames sample the gait phase every kFarPhaseFrames-th frame (the feet's stride is slow beside
  // a frame), carry it on at the stride rate between and take kFarPhasePull of a sample's difference.
  static constexpr int kFarPhaseFrames = 2;
  static constexpr double kFarPhasePull = 0.5;
  // Seconds over which the rules' share of the edit fades out below kFull, and back in, and over which
  // a switch's difference fades.
  static constexpr double kDetailFadeSeconds = 0.5;
  // The level of detail from this frame on (DetailLevel; docs/engine-integration.md, "Levels of
  // detail"). A change never jumps: where the shown edit's source changes (a solve after far frames,
  // the rules dropped at kFar) the difference is kept and fades out over kDetailFadeSeconds. `farSlot`
  // in [0, kFarRefreshFrames) staggers far characters' refreshes: a crowd gives its characters
  // different slots (e.g. i % kFarRefreshFrames) so that they do not all refresh on one frame.
  // Allocation-free; copies and saved states keep it, a sibling() starts at kFull.
  Status setDetailLevel(DetailLevel level, int farSlot = 0) {
    if (movedFrom())
      return makeError(ErrorCode::kInvalidArgument,
                       "EmotionController::setDetailLevel: this controller was moved from (assign it one made by create())");
    if (static_cast<unsigned>(level) > static_cast<unsigned>(DetailLevel::kFar))
      return makeError(ErrorCode::kInvalidArgument, "setDetailLevel: not a DetailLevel");
    if (!(farSlot >= 0 && farSlot < kFarRefreshFrames))
      return makeError(ErrorCode::kInvalidArgument,
                       "setDetailLevel: farSlot must be in [0, " + std::to_string(kFarRefreshFrames - 1) + "], got " + std::to_string(farSlot));
    if (level == DetailLevel::kFar && level_ != DetailLevel::kFar) farCountdown_ = -1;  // the next frame solves, then the slot's wait
    level_ = level;
    farSlot_ = farSlot;
    return {};
  }
  DetailLevel detailLevel() const { return level_; }
  Status setTransitionTime(double seconds) {
    if (movedFrom())
      return makeError(ErrorCode::kInvalidArgument,
                       "EmotionController::setTransitionTime: this controller was moved from (assign it one made by create())");
    if (!(seconds >= 0.0 && seconds <= kMaxTransitionSeconds))
      return makeError(ErrorCode::kInvalidArgument, "setTransitionTime: must be in [0, " + detail::shortestNumber(kMaxTransitionSeconds) +
                                                        "] s, got " + detail::shortestNumber(seconds));
    settings_.transitionSeconds = seconds;
    blend_.setTransitionSeconds(seconds);
    return {};
  }

  // Runs any pending synthesis to completion now. For offline tools; a game lets update() do it.
  Status finishSynthesis();
  // Jumps to the end of the current transition (offline edits start fully applied).
  void completeTransition() {
    if (!movedFrom()) blend_.complete();
  }
  // Starts a new motion stream (e.g. the clip loops): resets extractors and classification, keeps
  // the recorded baseline features, the edit, the target and the effort's running means.
  void resetStream() {
    if (movedFrom()) return;
    baseline_.reset();
    shown_.reset();
    plant_.reset();
    ikContext_.reset();
    expression_.reset();
    haveGood_ = false;
    shownFar_ = false;
    farOffsetAge_ = kDetailFadeSeconds;
    farBinPhase_.fill(-1.0f);
    farFilled_ = 0;
    farLastBin_ = -1;
    farPhasePending_ = 0.0;
    std::fill(farFlags_.begin(), farFlags_.end(), std::uint8_t{0});
    rootStarted_ = false;
    rootStep_ = Vec3(0.0);
  }

  Classification classify() const { return movedFrom() ? Classification{} : shown_.classification(); }
  // The baseline's readings; stopped (no keyframes) unless ControllerSettings::classifyBaseline.
  Classification baselineClassification() const { return movedFrom() ? Classification{} : baseline_.classification(); }
  Pad clipFinal() const { return movedFrom() ? Pad{} : shown_.clipFinal(); }
  // Reads this character relative to its own neutral (neutral_calibration.hpp), both what is shown and
  // the baseline: the live and clip-final readings at once, the stable label from the next keyframe.
  // E.g. NeutralCalibration::fromNeutralReading(baselineClipFinal()) after a stretch of neutral motion
  // with classifyBaseline on. Synthesis does not depend on it.
  void setCalibration(const NeutralCalibration& calibration) {
    if (movedFrom()) return;
    shown_.setCalibration(calibration);
    baseline_.setCalibration(calibration);
  }
  Pad baselineClipFinal() const { return movedFrom() ? Pad{} : baseline_.clipFinal(); }
  SynthesisStatus synthesisStatus() const { return synthesis_.status(); }
  // Frames (stages) one synthesis takes when nothing defers it: 6 beside the expression layer, 9 with
  // the rules only.
  int synthesisStageCount() const { return synthesis_.stageCount(); }
  // The estimated microseconds of the synthesis stage due next, what a SynthesisBudget charges for it
  // (edit_synthesis.hpp, SynthesisStageCost).
  double nextSynthesisStageCost() const { return synthesis_.nextStageCost(); }
  std::optional<Pad> target() const { return request_; }
  // Coefficients of the edit being shown (or blended toward); all 1 when none.
  const RuleCoefficients& coefficients() const { return blend_.current() ? blend_.current()->coefficients : kNeutralCoefficients; }
  double effort() const { return blend_.current() ? blend_.current()->effort : 1.0; }
  const ControllerSettings& settings() const { return settings_; }
  const FrameReport& lastFrame() const { return report_; }
  // What the shown edit suggests for the game's own locomotion (the expression layer's tempo ratios,
  // blended and scaled like the edit; all 1 without a layer or an edit). Play the walk cycle at
  // playbackRate and move the root at speedScale times its speed.
  const TempoSuggestion& suggestedTempo() const { return expression_.tempo(); }
  // The suggested tempo as root motion, for a game whose character goes where its animation's root
  // goes: the factor for this frame's root displacement (the engine's extracted root motion, or its
  // capsule's move). `cycleAtSuggestedRate`: the game already plays the walk cycle at
  // suggestedTempo().playbackRate, which moves the root that much faster, so the rest of the speed is
  // left: speedScale / playbackRate; otherwise speedScale. 1 without a layer or an edit.
  double rootMotionScale(bool cycleAtSuggestedRate) const {
    const TempoSuggestion& t = suggestedTempo();
    return cycleAtSuggestedRate ? t.speedScale / t.playbackRate : t.speedScale;
  }
  // This frame's root motion: the input root's (joint 0's) travel over the ground since the previous
  // frame (native axes and skeleton units, its up component left in the pose), times
  // rootMotionScale(cycleAtSuggestedRate). Zero on the first frame, after resetStream() (call it where
  // the input's root jumps: a loop's wrap, a teleport) and on a pause; a refused frame leaves it as it was.
  Vec3 rootDisplacement(bool cycleAtSuggestedRate) const { return rootStep_ * rootMotionScale(cycleAtSuggestedRate); }
  // The gait phase of the baseline, as the expression layer reads it.
  const GaitPhase& gaitPhase() const { return expression_.gaitPhase(); }
  bool expressionActive() const { return !movedFrom() && expressionOn(settings_, *models_); }
  static bool expressionOn(const ControllerSettings& settings, const ModelBundle& models) {
    return settings.expression.enabled && models.hasExpressionLayer();
  }
  const BodyIkSolver<Rig>& ikSolver() const {
    assert(!movedFrom() && "EmotionController::ikSolver: the controller was moved from");
    return *ik_;
  }
  int baselineKeyframes() const { return synthesis_.baselineKeyframes(); }

  // Saving and restoring (docs/engine-integration.md, "Saving and restoring"): everything a frame
  // changes, as a blob that a controller created the same way (same skeleton, model bundle and
  // settings but intensity and transitionSeconds, which the blob carries) continues from bit for bit.
  // A blob is kStateHeaderBytes of header (magic, format version, payload size, the identities of the
  // settings, models and skeleton, an FNV-1a checksum), then the payload. The buffer is the caller's;
  // neither call allocates (restoring a longer synthesis error message than the one held excepted).
  static constexpr std::uint64_t kStateFormatVersion = 5;
  static constexpr std::size_t kStateHeaderBytes = 56;
  // Bytes saveState() writes now (header included); 0 for a moved-from controller. Fixed for a
  // configuration but for the length of the last synthesis error message (failures are rare).
  std::size_t stateSize() const;
  // Writes the state to the start of `out`, which must hold stateSize() bytes.
  Status saveState(std::span<std::byte> out) const;
  // Reads a blob saveState() wrote (bytes after it are ignored). A damaged or foreign blob is refused
  // with the reason and leaves the controller unchanged: truncated, wrong magic, another format
  // version, a checksum mismatch, another skeleton, model bundle or settings, a value out of range.
  Status restoreState(std::span<const std::byte> in);

 private:
  // What a saved state must have been saved with (hashes over the configuration, made by create()).
  struct StateIdentity {
    std::uint64_t settings = 0, models = 0, skeleton = 0;
  };
  static StateIdentity stateIdentity(const S& skeleton, const ModelBundle& models, const ControllerSettings& settings);

  // Every member that changes after construction; the rest (skeleton, models, solvers, the settings
  // but intensity and transitionSeconds, scratch each frame starts afresh) is the configuration.
  template <class A, class Self>
  static void visitState(A& a, Self& c) {
    a.within(c.settings_.intensity, 0.0, 1.0, "the intensity is out of [0, 1]");
    a.within(c.settings_.transitionSeconds, 0.0, kMaxTransitionSeconds, "the transition time is out of [0, 60] s");
    a(c.expression_, c.ikContext_, c.baseline_, c.shown_, c.synthesis_, c.blend_, c.edited_);
    a(c.baselineRoles_, c.shownRoles_, c.localRoles_, c.heading_, c.haveGood_);
    a(c.effortTracker_, c.effortRecorder_, c.plant_, c.request_, c.report_);
    a.enumeration(c.level_, DetailLevel::kFar, "the detail level is out of range");
    a.bounded(c.farSlot_, 0, kFarRefreshFrames - 1, "the far refresh slot is out of range");
    a.bounded(c.farCountdown_, -1, kFarRefreshFrames - 1, "the far refresh countdown is out of range");
    a.within(c.farElapsed_, 0.0, kFarRefreshFrames * kMaxFrameStep, "the time since the last refresh is out of range");
    a.within(c.ruleWeight_, 0.0, 1.0, "the rules' weight is out of [0, 1]");
    a.within(c.farPhase_, 0.0, 1.0, "the far phase is out of [0, 1]");
    a.within(c.farOffsetAge_, 0.0, kDetailFadeSeconds, "the offset's age is out of range");
    a.bounded(c.farFilled_, 0, kFarPhaseBins, "the far bin count is out of range");
    a.bounded(c.farLastBin_, -1, kFarPhaseBins - 1, "the last far bin is out of range");
    a.within(c.farPhasePending_, 0.0, kFarPhaseFrames * kMaxFrameStep, "the far gait phase's pending time is out of range");
    a(c.shownFar_, c.farRecordDue_, c.farBinPhase_, c.farBins_, c.farOffset_, c.farFlags_, c.showClassified_, c.baselineRecorded_);
    a(c.rootStarted_, c.rootLast_, c.rootStep_);
  }

  EmotionController(const S& skeleton, std::shared_ptr<const ModelBundle> models, const ControllerSettings& settings,
                    std::shared_ptr<const BodyIkSolver<Rig>> ik, std::shared_ptr<const ExpressionRig<Rig>> rig, const LmaFeatureExtractor& extractor,
                    const StateIdentity& identity);

  // Baseline: forward kinematics, roles, heading frame, effort tracking, features (recorded for the
  // fit) and classification. edited_ holds the baseline pose.
  void observeBaseline(double step, double phaseStep);

  // The expression pass applied to edited_ (the baseline pose on entry) and to the IK's kinematics,
  // localRoles_ then the changed pose's. Returns whether anything was applied (some edit with weight,
  // and a layer).
  bool applyExpression(double intensity);

  // The expression layer, then the blended rules' targets, solved. edited_ holds the baseline pose on
  // entry, the edited one after.
  void applyEdit(double step);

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

  void capArmReach(RuleTargets& blended) const;

  // Runs a synthesis stage when one is due and the budget allows; true when an edit arrived (its transition begun).
  bool runSynthesisStage();

  // The far level's cache (DetailLevel::kFar): the edit as each joint's change of the baseline (rig
  // space: rotation w x y z, translation, a spare) in kFarPhaseBins bins over the gait phase, since the
  // edit depends on where the stride is. Every solved frame, at any level, writes its phase's bin (with
  // the phase it was taken at), so the bins are warm when a character goes far; a far frame
  // interpolates the two filled bins around its phase. A crowd's far frames wait on memory as much as
  // on arithmetic, so a bin is a run of the joints the edit moves only (a third of a body's, typically),
  // in 16-bit fixed point (FarSample: rotations in units of 1/32767, translations of farUnit_, errors
  // below 1e-4 rad and 1e-4 body scales). The fading offset (FarChange) stays single precision.
  using FarChange = std::array<float, 8>;
  using FarSample = std::array<std::int16_t, 8>;
  struct FarLookup {
    int lo = -1, hi = -1;  // bins; -1: none filled
    float w = 0.0f;        // share of hi
  };
  FarLookup farLookup(double phase) const;
  // A joint's cached change at `at` (`slot`: its place in a bin's run of moved joints), then the fading
  // offset on top when it has one; `r` of unit length.
  void farChange(std::size_t j, std::size_t slot, const FarLookup& at, float offsetWeight, Quat& r, Vec3& t) const;
  // The layer-quality edit (`pose`, over `base`) into the bins at the baseline's phase.
  void captureFar(const Pose& base, const Pose& pose);
  // A far frame: the gait phase advanced by `step` (0: held) from the game's pose, then the cache at
  // that phase on it, written straight to its output.
  void showFar(std::span<const Vec3> translations, std::span<const Quat> rotations, std::span<Vec3> outT, std::span<Quat> outR, double step);
  // Seamless refreshes and switches: at a solve after far frames, keepShown() notes what the cache
  // shows at this frame's phase; after the solve startOffset() keeps the difference, which then fades
  // out over kDetailFadeSeconds (applyOffset()).
  void keepShown();
  void startOffset();
  void applyOffset();
  float offsetWeight() const { return static_cast<float>(std::max(0.0, 1.0 - farOffsetAge_ / kDetailFadeSeconds)); }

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

  // The game's pose into the working one (edited_).
  template <class In>
  void readWorking(const In& in) {
    for (int j = 0; j < static_cast<int>(edited_.rotations.size()); ++j) {
      const auto k = static_cast<std::size_t>(j);
      edited_.translations[k] = in.translation(j);
      edited_.rotations[k] = in.rotation(j);
      work_.convertJoint(edited_.translations[k], edited_.rotations[k]);
    }
  }
  // The shown pose (`t`, `r`: the working frame when `working`, else the game's) to `out`, as
  // poseOutput() and the joint weights ask; against `in` unless `inputValid` is false (a refused pose:
  // then the shown pose as it is, or no change).
  template <class In, class Out>
  void writeShown(const In& in, bool inputValid, std::span<const Vec3> t, std::span<const Quat> r, bool working, Out& out) const;
  // The input root's travel over the ground since the last frame (rootDisplacement()).
  void followRoot(const Vec3& root, bool paused);

  const Rig& rig() const { return work_.view(); }
  void convertPose(std::span<const Vec3> translations, std::span<const Quat> rotations, std::span<Vec3> outT, std::span<Quat> outR) const {
    work_.convertPose(translations, rotations, outT, outR);
  }

  const S* skeleton_;
  RightHandedRig<S> work_;
  std::shared_ptr<const ModelBundle> models_;
  ControllerSettings settings_;
  std::shared_ptr<const BodyIkSolver<Rig>> ik_;  // immutable; shared by copies and siblings
  // What a far frame reads, together (a crowd's far frames wait on memory): the level and the far
  // cache, the root's travel, the output's form, the heading; the gait phase follows in expression_.
  DetailLevel level_ = DetailLevel::kFull;
  int farSlot_ = 0;
  int farCountdown_ = 0;                          // far frames left until the next refresh; -1: entering kFar
  double farElapsed_ = 0.0;                       // seconds since the last solved frame, while kFar
  double ruleWeight_ = 1.0;                       // the rules' share of the edit: 1 at kFull, fading to 0 below it beside the layer
  double farPhase_ = 0.0;                         // the gait phase the cache is read at
  double farOffsetAge_ = kDetailFadeSeconds;      // seconds since the offset was taken; kDetailFadeSeconds: none
  bool shownFar_ = false;                         // the last frame showed the cache
  bool farRecordDue_ = false;                     // the fit still lacks baseline keyframes: far solves keep the extractor's 1/6 s
  std::array<float, kFarPhaseBins> farBinPhase_;  // each bin's phase; -1: empty
  int farFilled_ = 0;                             // bins filled
  int farLastBin_ = -1;                           // the bin the last capture wrote, with the edit steady; -1: none
  double farPhasePending_ = 0.0;                  // seconds of far frames since the gait phase's last sample
  std::vector<FarSample> farBins_;                // kFarPhaseBins runs of room for every joint; each starts with the moved joints, in joint order
  float farUnit_ = 0.0f;                          // a FarSample's translation unit: kFarReach body scales / 32767
  static constexpr double kFarReach = 4.0;  // body scales: the largest translation change a bin holds (an edit moves the root by a fraction of one)
  std::vector<FarChange> farOffset_;        // per joint: what the last source showed over the new one's edit
  std::vector<std::uint8_t> farFlags_;      // per joint: kFarMoved | kFarOffset
  static constexpr std::array<Role, 3> kFarChainRoles{Role::kPelvis, Role::kLeftAnkle, Role::kRightAnkle};  // what the gait phase reads
  std::array<int, 3> farChainEnds_{};  // configuration: kFarChainRoles' joints, whose chains a far frame walks up to the root
  CanonicalFrame farCanonical_;
  static constexpr std::uint8_t kFarMoved = 1, kFarOffset = 2;
  bool haveGood_ = false;
  FrameReport report_;
  HeadingFrame heading_;
  PoseOutput output_ = PoseOutput::kPose;
  std::vector<float> weights_;  // per joint; empty: every joint fully edited
  bool rootStarted_ = false;    // rootLast_ holds a frame's root
  Vec3 rootLast_{0.0};          // the input root's translation on the last frame (native)
  Vec3 rootStep_{0.0};          // its travel over the ground since the frame before

  ExpressionPass<Rig> expression_;
  BodyIkContext ikContext_;
  StreamClassifier baseline_, shown_;
  EditSynthesis synthesis_;
  EditBlend blend_;

  Pose edited_;
  PerRole<Vec3> baselineRoles_{}, shownRoles_{}, localRoles_{};

  EffortTracker effortTracker_;
  EffortWindowRecorder effortRecorder_;
  FootPlantFilter plant_;
  std::optional<Pad> request_;
  StateIdentity identity_;

  Pose layerBase_;                // scratch: the baseline of a solved frame
  Pose unsolved_;                 // scratch: the pose before the solve, while the rules fade
  bool showClassified_ = true;    // the shown stream's extractor has seen every frame since its last restart
  bool baselineRecorded_ = true;  // the baseline's extractor saw the last frame (observeBaseline())
  Pose farShown_;                 // scratch: a far frame's pose, when the output is more than the pose as shown
};

}  // namespace eemc

#include <eemc/impl/emotion_controller_impl.hpp>
