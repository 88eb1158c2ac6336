#pragma once
// Bodies of EmotionController's larger members (included by emotion_controller.hpp). Defined out of the
// class so that a game can compile them once: `extern template class eemc::EmotionController<Rig>;`
// where the controller is used, `template class eemc::EmotionController<Rig>;` in one source file
// (docs/engine-integration.md, "Compile time").
#include <eemc/emotion_controller.hpp>

namespace eemc {

template <HumanoidSkeleton S>
Result<EmotionController<S>> EmotionController<S>::create(const S& skeleton, std::shared_ptr<const ModelBundle> models, ControllerSettings settings) {
  if (!models) return makeError(ErrorCode::kInvalidArgument, "EmotionController: no model bundle");
  if (!models->hasGenerator()) return makeError(ErrorCode::kInvalidArgument, "EmotionController: the model bundle has no generator");
  if (settings.synthesis.generator == GeneratorMode::kDirect && !models->hasDirectForests())
    return makeError(ErrorCode::kInvalidArgument, "EmotionController: direct generator requested but the bundle has no direct forests");
  if (auto st = validate(settings); !st) return st.error();
  const RightHandedRig<S> work(skeleton);  // the solvers are built on a view of their own, before the controller exists
  const Rig& view = work.view();
  auto ik = BodyIkSolver<Rig>::create(view, settings.ik);
  if (!ik) return ik.error();
  auto extractor = LmaFeatureExtractor::create(ik->bodyScale(), restSpineFromRest(restRolePositions(view)));
  if (!extractor) return extractor.error();
  auto rig = ExpressionRig<Rig>::create(view);
  if (!rig) return rig.error();
  const StateIdentity identity = stateIdentity(skeleton, *models, settings);
  return EmotionController(skeleton, std::move(models), settings, std::make_shared<const BodyIkSolver<Rig>>(std::move(ik).value()),
                           std::make_shared<const ExpressionRig<Rig>>(std::move(rig).value()), *extractor, identity);
}

template <HumanoidSkeleton S>
Status EmotionController<S>::validate(const ControllerSettings& s) {
  auto bad = [](const char* field, const std::string& rule, double v) {
    return Status(makeError(ErrorCode::kInvalidArgument,
                            std::string("ControllerSettings::") + field + " must be " + rule + ", got " + detail::shortestNumber(v)));
  };
  if (!(s.transitionSeconds >= 0.0 && s.transitionSeconds <= kMaxTransitionSeconds))
    return bad("transitionSeconds", "in [0, " + detail::shortestNumber(kMaxTransitionSeconds) + "] s", s.transitionSeconds);
  if (!(s.intensity >= 0.0 && s.intensity <= 1.0)) return bad("intensity", "in [0, 1]", s.intensity);
  const EditSynthesisSettings& y = s.synthesis;
  if (!(y.baselineCapacity >= 1 && y.baselineCapacity <= kMaxBaselineKeyframes))
    return bad("synthesis.baselineCapacity", "in [1, " + std::to_string(kMaxBaselineKeyframes) + "]", y.baselineCapacity);
  if (!(y.minBaselineKeyframes >= 1 && y.minBaselineKeyframes <= y.baselineCapacity))
    return bad("synthesis.minBaselineKeyframes", "in [1, synthesis.baselineCapacity]", y.minBaselineKeyframes);
  const ExpressionSettings& x = s.expression;
  if (!(x.rulesShare >= 0.0 && x.rulesShare <= 1.0)) return bad("expression.rulesShare", "in [0, 1]", x.rulesShare);
  if (!(x.effortShare >= 0.0 && x.effortShare <= 1.0)) return bad("expression.effortShare", "in [0, 1]", x.effortShare);
  if (!(x.rulesReachBack >= 0.0 && x.rulesReachBack <= 1.0)) return bad("expression.rulesReachBack", "in [0, 1]", x.rulesReachBack);
  if (!(x.kernelWidth == 0.0 || (x.kernelWidth >= ExpressionLayer::kMinKernelWidth && x.kernelWidth <= ExpressionLayer::kMaxKernelWidth)))
    return bad("expression.kernelWidth",
               "0 (the layer's own) or in [" + detail::shortestNumber(ExpressionLayer::kMinKernelWidth) + ", " +
                   detail::shortestNumber(ExpressionLayer::kMaxKernelWidth) + "]",
               x.kernelWidth);
  const PowellSettings& p = y.powell;
  if (!(p.maxEvaluations >= 1)) return bad("synthesis.powell.maxEvaluations", ">= 1", p.maxEvaluations);
  if (!(p.maxIterations >= 1)) return bad("synthesis.powell.maxIterations", ">= 1", p.maxIterations);
  if (!(p.relativeTolerance >= 0.0 && std::isfinite(p.relativeTolerance)))
    return bad("synthesis.powell.relativeTolerance", "finite and >= 0", p.relativeTolerance);
  if (!(p.absoluteTolerance >= 0.0 && std::isfinite(p.absoluteTolerance)))
    return bad("synthesis.powell.absoluteTolerance", "finite and >= 0", p.absoluteTolerance);
  if (!(p.lineTolerance > 0.0 && std::isfinite(p.lineTolerance))) return bad("synthesis.powell.lineTolerance", "finite and > 0", p.lineTolerance);
  if (!(p.initialStep > 0.0 && std::isfinite(p.initialStep))) return bad("synthesis.powell.initialStep", "finite and > 0", p.initialStep);
  return {};
}

template <HumanoidSkeleton S>
Status EmotionController<S>::update(std::span<const Vec3> translations, std::span<const Quat> rotations, double dt, std::span<Vec3> outTranslations,
                                    std::span<Quat> outRotations) {
  if (movedFrom())
    return makeError(ErrorCode::kInvalidArgument, "EmotionController::update: this controller was moved from (assign it one made by create())");
  const int n = SkeletonTraits<S>::jointCount(*skeleton_);
  if (static_cast<int>(outTranslations.size()) != n || static_cast<int>(outRotations.size()) != n)
    return makeError(ErrorCode::kInvalidArgument, "EmotionController::update: output spans must have one entry per joint");
  auto rejectWithLastGood = [&](Error e) {
    if (haveGood_) {
      convertPose(edited_.translations, edited_.rotations, outTranslations, outRotations);
    }
    return Status(std::move(e));
  };
  if (auto st = validatePose(*skeleton_, translations, rotations); !st) return rejectWithLastGood(st.error());
  if (haveGood_ && !(dt == 0.0 || (dt >= kLmaMinStep && dt <= kMaxHitchSeconds)))
    return rejectWithLastGood(makeError(
        ErrorCode::kInvalidArgument, "EmotionController::update: dt must be 0 (a pause) or between 1e-5 s and an hour, got " + std::to_string(dt)));
  if (haveGood_ && dt == 0.0) {
    report_ = FrameReport{};
    report_.held = true;
    report_.blend = blend_.progress();
    if (layer_.mode == EditLayer::kFar)  // far frames keep no pose of their own: the layer, held, on this one
      showLayer(translations, rotations, outTranslations, outRotations);
    else
      convertPose(edited_.translations, edited_.rotations, outTranslations, outRotations);
    return {};
  }
  const bool far = level_ == DetailLevel::kFar && haveGood_;
  if (far && farCountdown_ > 0) {  // between refreshes: the cached edit on this frame's baseline
    --farCountdown_;
    farElapsed_ = std::min(farElapsed_ + dt, kMaxFrameStep);
    const bool edited = report_.edited;  // of the last solve, which the layer carries
    report_ = FrameReport{};
    report_.edited = edited;
    runSynthesisStage();
    report_.timeStep = std::min(dt, kMaxFrameStep);
    report_.blend = blend_.progress();
    report_.layered = true;
    layer_.step = std::min(layer_.step + 1, kFarRefreshFrames);
    showLayer(translations, rotations, outTranslations, outRotations);
    return {};
  }
  // A far refresh advances by the time since the last solved frame, as if the game ran the character
  // at that rate.
  const double step = haveGood_ ? std::min(far ? farElapsed_ + dt : dt, kMaxFrameStep) : 0.0;  // (farElapsed_ is at most that)
  farElapsed_ = 0.0;

  convertPose(translations, rotations, edited_.translations, edited_.rotations);
  // The layer is fed while far and for the catch-up after it; then the solved pose shows again.
  const bool layered = far || layer_.mode != EditLayer::kOff;
  if (layered) {
    std::copy(edited_.translations.begin(), edited_.translations.end(), layerBase_.translations.begin());
    std::copy(edited_.rotations.begin(), edited_.rotations.end(), layerBase_.rotations.begin());
  }
  observeBaseline(step);

  report_ = FrameReport{};
  runSynthesisStage();
  blend_.advance(step);
  {  // the rules' share of the edit follows the level (kMiddle and kFar beside the layer: none)
    const double to = level_ == DetailLevel::kFull || !expressionActive() ? 1.0 : 0.0;
    const double rate = step / kDetailFadeSeconds;
    ruleWeight_ = to > ruleWeight_ ? std::min(to, ruleWeight_ + rate) : std::max(to, ruleWeight_ - rate);
  }
  report_.timeStep = step;
  report_.blend = blend_.progress();
  applyEdit(step);

  if (level_ == DetailLevel::kFull) {
    forwardKinematics(rig(), edited_, ikContext_.worldPos, ikContext_.worldRot);  // scratch again, after the solve
    canonicalRolePositions(rig(), ikContext_.worldPos, shownRoles_);
    // After frames it did not see, the shown stream's windows start afresh (its estimates keep their history).
    if (!showClassified_) shown_.restartFeatures();
    shown_.push(shownRoles_, step, *models_);
    showClassified_ = true;
  } else {
    showClassified_ = false;
  }
  if (layered) {
    if (far && layer_.mode == EditLayer::kOff) {  // entering kFar on a solved frame: the layer starts at its edit
      captureLayer(layerBase_, true);
      layer_.step = kFarRefreshFrames;
      farCountdown_ = farSlot_;
    } else if (far || layer_.mode == EditLayer::kFar) {  // a refresh, or leaving kFar: from what the last frame showed
      captureLayer(layerBase_, false);
      layer_.step = 1;
      farCountdown_ = kFarRefreshFrames - 1;
    } else {  // catching up after kFar: toward each frame's solve
      ++layer_.step;
      captureTarget(layerBase_);
    }
    layer_.mode = far ? EditLayer::kFar : layer_.step < kFarRefreshFrames ? EditLayer::kCatchUp : EditLayer::kOff;
    if (layer_.mode != EditLayer::kOff) applyLayer(layerBase_.translations, layerBase_.rotations, edited_.translations, edited_.rotations);
  }
  convertPose(edited_.translations, edited_.rotations, outTranslations, outRotations);
  haveGood_ = true;
  return {};
}

template <HumanoidSkeleton S>
void EmotionController<S>::runSynthesisStage() {
  if (!synthesis_.stageDue()) return;
  if (!settings_.synthesisBudget || settings_.synthesisBudget->take()) {
    if (auto done = synthesis_.step()) blend_.begin(done);
  } else {
    report_.synthesisDeferred = true;
  }
}

namespace detail::edit_layer {
inline Quat toQuat(const std::array<float, 4>& q) { return Quat(q[0], q[1], q[2], q[3]); }
inline std::array<float, 4> toFloats(const Quat& q) {
  return {static_cast<float>(q.w), static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(q.z)};
}
inline Vec3 toVec(const std::array<float, 3>& v) { return Vec3(v[0], v[1], v[2]); }
inline std::array<float, 3> toFloats(const Vec3& v) { return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)}; }
// A joint's change at weight w: rotation (normalised lerp, the shorter way) and translation.
template <class Joint>
std::pair<Quat, Vec3> changeAt(const Joint& j, double w) {
  const Quat a = toQuat(j.fromR);
  Quat b = toQuat(j.toR);
  if (glm::dot(a, b) < 0.0) b = -b;
  const Vec3 ta = toVec(j.fromT), tb = toVec(j.toT);
  return {glm::normalize(a + w * (b - a)), ta + w * (tb - ta)};
}
}  // namespace detail::edit_layer

template <HumanoidSkeleton S>
void EmotionController<S>::captureLayer(const Pose& baseline, bool entering) {
  using namespace detail::edit_layer;
  const double w = layer_.weight();
  for (std::size_t j = 0; j < layer_.joints.size(); ++j) {
    auto& c = layer_.joints[j];
    if (!entering && !c.still) {
      const auto [r, t] = changeAt(c, w);
      c.fromR = toFloats(r);
      c.fromT = toFloats(t);
    }
    // A joint the edit left as it was gets no change at all (not q q* rounded), so far frames skip it.
    const bool still = edited_.rotations[j] == baseline.rotations[j] && edited_.translations[j] == baseline.translations[j];
    c.toR = still ? std::array<float, 4>{1, 0, 0, 0} : toFloats(edited_.rotations[j] * glm::conjugate(baseline.rotations[j]));
    c.toT = still ? std::array<float, 3>{} : toFloats(edited_.translations[j] - baseline.translations[j]);
    if (entering || c.still) {
      c.fromR = c.toR;
      c.fromT = c.toT;
    }
    c.still = still && c.fromR == c.toR && c.fromT == c.toT;
  }
}

template <HumanoidSkeleton S>
void EmotionController<S>::captureTarget(const Pose& baseline) {
  using namespace detail::edit_layer;
  for (std::size_t j = 0; j < layer_.joints.size(); ++j) {
    auto& c = layer_.joints[j];
    const bool still = edited_.rotations[j] == baseline.rotations[j] && edited_.translations[j] == baseline.translations[j];
    c.toR = still ? std::array<float, 4>{1, 0, 0, 0} : toFloats(edited_.rotations[j] * glm::conjugate(baseline.rotations[j]));
    c.toT = still ? std::array<float, 3>{} : toFloats(edited_.translations[j] - baseline.translations[j]);
    c.still = still && c.fromR == c.toR && c.fromT == c.toT;
  }
}

template <HumanoidSkeleton S>
void EmotionController<S>::applyLayer(std::span<const Vec3> baseT, std::span<const Quat> baseR, std::span<Vec3> outT, std::span<Quat> outR) const {
  const double w = layer_.weight();
  for (std::size_t j = 0; j < baseR.size(); ++j) {
    const auto& c = layer_.joints[j];
    if (c.still) {
      outR[j] = baseR[j];
      outT[j] = baseT[j];
      continue;
    }
    const auto [r, t] = detail::edit_layer::changeAt(c, w);
    outR[j] = glm::normalize(r * baseR[j]);  // float changes: renormalised
    outT[j] = baseT[j] + t;
  }
}

template <HumanoidSkeleton S>
void EmotionController<S>::showLayer(std::span<const Vec3> translations, std::span<const Quat> rotations, std::span<Vec3> outT,
                                     std::span<Quat> outR) {
  if (work_.mirrors()) {  // the layer is in the working (right-handed) frame
    convertPose(translations, rotations, layerBase_.translations, layerBase_.rotations);
    applyLayer(layerBase_.translations, layerBase_.rotations, layerBase_.translations, layerBase_.rotations);
    convertPose(layerBase_.translations, layerBase_.rotations, outT, outR);
  } else {
    applyLayer(translations, rotations, outT, outR);
  }
}

template <HumanoidSkeleton S>
Status EmotionController<S>::setTargetPAD(const Pad& pad) {
  if (movedFrom())
    return makeError(ErrorCode::kInvalidArgument, "EmotionController::setTargetPAD: this controller was moved from (assign it one made by create())");
  if (!isValidPad(pad))
    return makeError(ErrorCode::kInvalidArgument, "setTargetPAD: every axis must be a finite number in [-1, 1], got (" + std::to_string(pad.p) +
                                                      ", " + std::to_string(pad.a) + ", " + std::to_string(pad.d) + ")");
  request_ = pad;
  const std::optional<SynthesizedEdit>& shown = blend_.current();
  synthesis_.request(pad, shown ? std::optional<Pad>(shown->pad) : std::nullopt);
  return {};
}

template <HumanoidSkeleton S>
Status EmotionController<S>::finishSynthesis() {
  if (movedFrom())
    return makeError(ErrorCode::kInvalidArgument,
                     "EmotionController::finishSynthesis: this controller was moved from (assign it one made by create())");
  while (synthesis_.status() == SynthesisStatus::kInProgress) {
    if (synthesis_.baselineKeyframes() < settings_.synthesis.minBaselineKeyframes)
      return makeError(ErrorCode::kInvalidArgument, "finishSynthesis: only " + std::to_string(synthesis_.baselineKeyframes()) +
                                                        " baseline keyframes recorded; need " +
                                                        std::to_string(settings_.synthesis.minBaselineKeyframes));
    if (auto done = synthesis_.step()) blend_.begin(done);
  }
  return synthesis_.lastError().empty() ? Status{} : Status(makeError(ErrorCode::kInvalidArgument, synthesis_.lastError()));
}

template <HumanoidSkeleton S>
EmotionController<S>::EmotionController(const S& skeleton, std::shared_ptr<const ModelBundle> models, const ControllerSettings& settings,
                                        std::shared_ptr<const BodyIkSolver<Rig>> ik, std::shared_ptr<const ExpressionRig<Rig>> rig,
                                        const LmaFeatureExtractor& extractor, const StateIdentity& identity)
    : skeleton_(&skeleton),
      work_(skeleton),
      models_(std::move(models)),
      settings_(settings),
      ik_(std::move(ik)),
      expression_(std::move(rig), ik_->bodyScale(), SkeletonTraits<S>::jointCount(skeleton)),
      baseline_(extractor, models_->classifierContextWindows(), settings.classifyBaseline),
      shown_(extractor, models_->classifierContextWindows()),
      synthesis_(models_, settings.synthesis, expressionOn(settings, *models_) ? kFitRulesBesideLayer : kFitEveryRule),
      blend_(settings.transitionSeconds),
      identity_(identity) {
  const int n = SkeletonTraits<S>::jointCount(skeleton);
  edited_ = Pose(n);
  layerBase_ = Pose(n);
  unsolved_ = Pose(n);
  layer_.joints.assign(static_cast<std::size_t>(n), {});
  ikContext_.prepare(*ik_);
}

template <HumanoidSkeleton S>
void EmotionController<S>::observeBaseline(double step) {
  // Into the IK's own arrays: a solve this frame starts from exactly this pose, so it need not
  // compute them again.
  forwardKinematics(rig(), edited_, ikContext_.worldPos, ikContext_.worldRot);
  canonicalRolePositions(rig(), ikContext_.worldPos, baselineRoles_);
  followHeadingFrame(baselineRoles_, heading_);
  for (std::size_t r = 0; r < kRoleCount; ++r) localRoles_[r] = heading_.toLocal(baselineRoles_[r]);
  effortTracker_.update(localRoles_, baselineRoles_[index(Role::kPelvis)].y, step);
  expression_.observe(baselineRoles_, heading_, step);
  std::array<Vec3, 3> effectorPos, effectorShift;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t e = i < 2 ? i : 4;  // l_wrist, r_wrist, neck in kEffortRoles
    effectorPos[i] = baselineRoles_[index(kEffortRoles[e])];
    effectorShift[i] = effortTracker_.worldShiftPerUnit(e, heading_);
  }
  if (baseline_.extractor().sampleCount() == 0) effortRecorder_.start(effectorPos, effectorShift);
  if (const LmaKeyframe* kf = baseline_.push(baselineRoles_, step, *models_))
    synthesis_.recordBaseline(kf->features,
                              effortRecorder_.close(effectorPos, effectorShift, kf->tEnd - kf->tStart, baseline_.extractor().bodyScale()));
}

template <HumanoidSkeleton S>
bool EmotionController<S>::applyExpression(double intensity) {
  if (!expressionActive()) return false;
  auto forEachEdit = [this](auto&& visit) { blend_.forEach([&](const SynthesizedEdit& e, double share) { visit(e.pad, share); }); };
  if (!expression_.apply(models_->expressionLayer(), settings_.expression, intensity, forEachEdit, edited_.translations, edited_.rotations,
                         ikContext_.worldPos, ikContext_.worldRot, heading_, ik_->bodyScale()))
    return false;
  canonicalRolePositions(rig(), ikContext_.worldPos, shownRoles_);  // scratch: the layered pose's roles
  for (std::size_t r = 0; r < kRoleCount; ++r) localRoles_[r] = heading_.toLocal(shownRoles_[r]);
  return true;
}

// The rules reach for the wrists along the arm, which on a layered pose straightens elbows the actors
// bend. A wrist target may go no farther from its shoulder than the layered wrist, plus
// rulesReachBack of the way out to the input's reach where the input's arm is the straighter: the
// rules still swing and lift the arm, and never unbend an elbow past the input's.
template <HumanoidSkeleton S>
void EmotionController<S>::capArmReach(RuleTargets& blended) const {
  const Role shoulders[2] = {Role::kLeftShoulder, Role::kRightShoulder};
  const Role wrists[2] = {Role::kLeftWrist, Role::kRightWrist};
  for (int side = 0; side < 2; ++side) {
    const Vec3& shoulder = localRoles_[index(shoulders[side])];
    const double layered = glm::length(localRoles_[index(wrists[side])] - shoulder);
    const double input = glm::length(baselineRoles_[index(wrists[side])] - baselineRoles_[index(shoulders[side])]);
    const double cap = layered + settings_.expression.rulesReachBack * std::max(0.0, input - layered);
    const Vec3 reach = blended.wrist[side] - shoulder;
    const double d = glm::length(reach);
    if (d > cap) blended.wrist[side] = shoulder + reach * (cap / d);
  }
}

template <HumanoidSkeleton S>
void EmotionController<S>::applyEdit(double step) {
  const double s = ik_->bodyFactor();
  const Role ankles[2] = {Role::kLeftAnkle, Role::kRightAnkle};
  double pitchSum = 0.0;
  const bool layered = expressionActive();
  const bool layerApplied = applyExpression(settings_.intensity);
  const double k = settings_.intensity;
  // Below kFull beside the layer the rules and their solve are faded out: the solved pose blends into
  // the unsolved one by ruleWeight_ (weighting the targets instead would not fade the solve's own
  // changes, such as the pelvis drop that lets the legs reach).
  if (ruleWeight_ <= 0.0) {  // edited_ holds the baseline pose, or the layer's
    for (int side = 0; side < 2; ++side) plant_.filter(side, baselineRoles_[index(ankles[side])], Vec3(0.0), step, s);
    ikContext_.recordUnsolved(edited_.rotations);
    return;
  }
  const RuleTargets none = baselineTargets();
  RuleTargets blended = none;
  const double ruleScale = layered ? settings_.expression.rulesShare : 1.0;
  const double effortScale = layered ? settings_.expression.effortShare : 1.0;  // a livelier swing
  auto add = [&blended](double w, const RuleTargets& to, const RuleTargets& from) {
    blended.pelvis += w * (to.pelvis - from.pelvis);
    blended.neck += w * (to.neck - from.neck);
    for (int side = 0; side < 2; ++side) {
      blended.wrist[side] += w * (to.wrist[side] - from.wrist[side]);
      blended.elbow[side] += w * (to.elbow[side] - from.elbow[side]);
      blended.ankle[side] += w * (to.ankle[side] - from.ankle[side]);
    }
  };
  const double total = k * blend_.forEach([&](const SynthesizedEdit& e, double share) {
    const RuleTargets t = applyHeuristicRules(withEffort(e.effort), e.coefficients, e.pad, s);
    if (ruleScale == effortScale || e.effort == 1.0) {
      add(k * share * ruleScale, t, none);
    } else {  // the posture rules and the effort's oscillation change, each at its own share
      const RuleTargets still = applyHeuristicRules(localRoles_, e.coefficients, e.pad, s);
      add(k * share * ruleScale, still, none);
      // A calmer swing keeps the rules' share: the layer already narrows the calm styles' swing, and
      // taking the input's swing out a second time folds hands into the body.
      add(k * share * (e.effort < 1.0 ? ruleScale : effortScale), t, still);
    }
    pitchSum += k * share * t.neckPitch;
  });
  if (layerApplied) {  // the layer's stance: the feet apart (or together) sideways
    const double half = 0.5 * expression_.sample().stanceWidth * ik_->bodyScale();
    blended.ankle[0].x -= half;
    blended.ankle[1].x += half;
    capArmReach(blended);  // after the rules, which would unbend the layer's elbows
  }
  if (total <= 0.0) {  // edited_ holds the baseline pose, or the layer's
    for (int side = 0; side < 2; ++side) plant_.filter(side, baselineRoles_[index(ankles[side])], Vec3(0.0), step, s);
    ikContext_.recordUnsolved(edited_.rotations);
    return;
  }
  BodyIkTargets targets;
  targets.pelvis = heading_.toWorld(blended.pelvis);
  targets.neck = heading_.toWorld(blended.neck);
  // The filter latches the mix's offset per unit of edit weight, and the weight of this frame scales
  // it back: a foot planted while an edit fades in or out follows the fade (a few millimetres per
  // frame) instead of jumping when the weight reaches 0.
  for (int side = 0; side < 2; ++side) {
    const Vec3& ankle = baselineRoles_[index(ankles[side])];
    const Vec3 offset = heading_.directionToWorld(blended.ankle[side] - none.ankle[side]) / total;
    const auto i = static_cast<std::size_t>(side);
    targets.ankle[i] = ankle + total * plant_.filter(side, ankle, offset, step, s);
    targets.wrist[i] = heading_.toWorld(blended.wrist[side]);
    targets.elbow[i] = heading_.toWorld(blended.elbow[side]);
  }
  targets.neckPitch = pitchSum / total;
  targets.neckPitchWeight = layered ? 0.0 : std::min(1.0, total);
  targets.weight = std::min(1.0, total);
  if (layerApplied) targets.captured = expression_.capturedWorld();
  ikContext_.inputKinematicsReady = true;  // observeBaseline() left the baseline's kinematics there
  const int limit = ikContext_.spineIterationLimit;
  if (level_ != DetailLevel::kFull) ikContext_.spineIterationLimit = 1;
  const bool fading = ruleWeight_ < 1.0;
  if (fading) {
    std::copy(edited_.translations.begin(), edited_.translations.end(), unsolved_.translations.begin());
    std::copy(edited_.rotations.begin(), edited_.rotations.end(), unsolved_.rotations.begin());
  }
  report_.ik = ik_->solve(edited_.translations, edited_.rotations, targets, heading_, step, ikContext_);
  ikContext_.spineIterationLimit = limit;
  if (fading) {
    for (std::size_t j = 0; j < edited_.rotations.size(); ++j) {
      Quat solved = edited_.rotations[j];
      if (glm::dot(solved, unsolved_.rotations[j]) < 0.0) solved = -solved;
      edited_.rotations[j] = glm::normalize(unsolved_.rotations[j] + ruleWeight_ * (solved - unsolved_.rotations[j]));
      edited_.translations[j] = unsolved_.translations[j] + ruleWeight_ * (edited_.translations[j] - unsolved_.translations[j]);
    }
  }
  report_.edited = true;
}

// The blob's header, in this order, each a 64-bit little-endian word; the checksum covers the words
// before it and the payload. Versioning rule: the first two words never change meaning; any change to
// what the payload holds or its order raises kStateFormatVersion, and a build reads its own version only.
namespace detail::controller_state {
inline constexpr std::uint64_t kMagic = 0x54415453434d4545ull;  // "EEMCSTAT" in little-endian bytes
struct Header {
  std::uint64_t magic = kMagic, version = 0, payloadBytes = 0, settings = 0, models = 0, skeleton = 0, checksum = 0;
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.magic, s.version, s.payloadBytes, s.settings, s.models, s.skeleton, s.checksum);
  }
};
inline constexpr std::size_t kChecksumOffset = 48;
}  // namespace detail::controller_state

template <HumanoidSkeleton S>
typename EmotionController<S>::StateIdentity EmotionController<S>::stateIdentity(const S& skeleton, const ModelBundle& models,
                                                                                 const ControllerSettings& settings) {
  StateIdentity id;
  {  // intensity and transitionSeconds are state; the budget is the crowd's, not the character's
    auto h = detail::StateArchive::hashing();
    h(settings.classifyBaseline, settings.expression, settings.synthesis, settings.ik);
    id.settings = h.hash();
  }
  {  // the rig as the controller reads it
    using T = SkeletonTraits<S>;
    auto h = detail::StateArchive::hashing();
    const int n = T::jointCount(skeleton);
    h(n);
    for (int j = 0; j < n; ++j) {
      const int parent = T::parent(skeleton, j);
      const Vec3 offset = T::restOffset(skeleton, j);
      const Quat rest = restRotationOf(skeleton, j);
      h(parent, offset, rest);
    }
    const double unit = T::metresPerUnit(skeleton);
    h(unit);
    for (std::size_t r = 0; r < kRoleCount; ++r) {
      const int joint = T::roleJoint(skeleton, static_cast<Role>(r));
      h(joint);
    }
    const bool mirrored = RightHandedRig<S>(skeleton).mirrors();
    h(mirrored);
    id.skeleton = h.hash();
  }
  {  // Hashing every forest would cost each create() a pass over megabytes: the bundle is known instead
     // by its provenance, shape, standardiser and what it answers to fixed probes (a different model
     // answers differently).
    auto h = detail::StateArchive::hashing();
    const BundleProvenance& p = models.provenance();
    h(p.data, p.created, p.notes);
    const int context = models.classifierContextWindows();
    const bool direct = models.hasDirectForests(), layer = models.hasExpressionLayer();
    const std::size_t latent = models.latentForests().size();
    h(context, direct, layer, latent, models.standardiser().mean(), models.standardiser().scale());
    LmaFeatureVector probe{};
    for (std::size_t j = 0; j < kLmaFeatureCount; ++j)
      probe[j] = static_cast<float>(models.standardiser().mean()[j] + 0.5 * models.standardiser().scale()[j]);
    Pad read = models.classify(probe, probe);
    h(read);
    ModelBundle::GeneratorWorkspace ws = models.makeGeneratorWorkspace();
    for (const Pad& target : {Pad{0.6f, 0.5f, 0.4f}, Pad{-0.5f, -0.4f, -0.3f}}) {
      LmaFeatureVector out{};
      bool ok = models.generate(target, out, ws).ok();
      h(ok, out);
      if (direct) {
        ok = models.generateDirect(target, out).ok();
        h(ok, out);
      }
      if (layer) {
        ExpressionMix mix;
        models.expressionLayer().addTo(mix, target, 1.0);
        BlendedExpression blended;
        models.expressionLayer().blend(mix, blended);
        h(mix, blended);
      }
    }
    id.models = h.hash();
  }
  return id;
}

template <HumanoidSkeleton S>
std::size_t EmotionController<S>::stateSize() const {
  if (movedFrom()) return 0;
  auto m = detail::StateArchive::measuring();
  visitState(m, *this);
  return kStateHeaderBytes + m.size();
}

template <HumanoidSkeleton S>
Status EmotionController<S>::saveState(std::span<std::byte> out) const {
  if (movedFrom())
    return makeError(ErrorCode::kInvalidArgument, "EmotionController::saveState: this controller was moved from (assign it one made by create())");
  const std::size_t size = stateSize();
  if (out.size() < size)
    return makeError(ErrorCode::kInvalidArgument, "EmotionController::saveState: the buffer holds " + std::to_string(out.size()) +
                                                      " bytes, the state needs " + std::to_string(size) + " (stateSize())");
  const std::span<std::byte> payload = out.subspan(kStateHeaderBytes, size - kStateHeaderBytes);
  auto w = detail::StateArchive::writing(payload);
  visitState(w, *this);
  detail::controller_state::Header header{
      detail::controller_state::kMagic, kStateFormatVersion, payload.size(), identity_.settings, identity_.models, identity_.skeleton, 0};
  auto hw = detail::StateArchive::writing(out.first(kStateHeaderBytes));
  hw(header);
  header.checksum = detail::fnv1a(payload, detail::fnv1a(out.first(detail::controller_state::kChecksumOffset)));
  auto cw = detail::StateArchive::writing(out.subspan(detail::controller_state::kChecksumOffset, 8));
  cw(header.checksum);
  assert(w.ok() && hw.ok() && cw.ok() && w.size() == payload.size());
  return {};
}

template <HumanoidSkeleton S>
Status EmotionController<S>::restoreState(std::span<const std::byte> in) {
  auto refuse = [](const std::string& why) { return Status(makeError(ErrorCode::kInvalidArgument, "EmotionController::restoreState: " + why)); };
  if (movedFrom()) return refuse("this controller was moved from (assign it one made by create())");
  // Magic first, so that any other bytes are named as such; then the version, which decides the rest.
  detail::controller_state::Header header;
  if (in.size() >= 8) {
    auto r = detail::StateArchive::reading(in.first(8));
    r(header.magic);
    if (header.magic != detail::controller_state::kMagic) return refuse("not a saved EmotionController state (wrong magic)");
  }
  if (in.size() < kStateHeaderBytes)
    return refuse("truncated: " + std::to_string(in.size()) + " bytes, shorter than the " + std::to_string(kStateHeaderBytes) + "-byte header");
  auto hr = detail::StateArchive::reading(in.first(kStateHeaderBytes));
  hr(header);
  if (header.version != kStateFormatVersion)
    return refuse("format version " + std::to_string(header.version) + "; this build reads version " + std::to_string(kStateFormatVersion) +
                  " only (a blob resumes the build that saved it)");
  if (header.payloadBytes > in.size() - kStateHeaderBytes)
    return refuse("truncated: " + std::to_string(in.size()) + " bytes, the header says " + std::to_string(kStateHeaderBytes) + " + " +
                  std::to_string(header.payloadBytes));
  const std::span<const std::byte> payload = in.subspan(kStateHeaderBytes, static_cast<std::size_t>(header.payloadBytes));
  if (detail::fnv1a(payload, detail::fnv1a(in.first(detail::controller_state::kChecksumOffset))) != header.checksum)
    return refuse("checksum mismatch: the state is damaged");
  if (header.skeleton != identity_.skeleton) return refuse("saved for another skeleton (joints, rest pose, units or roles differ)");
  if (header.models != identity_.models) return refuse("saved with another model bundle");
  if (header.settings != identity_.settings)
    return refuse("saved with other ControllerSettings (all must match but intensity, transitionSeconds and synthesisBudget)");
  auto check = detail::StateArchive::checking(payload);
  visitState(check, *this);
  if (!check.ok()) return refuse(std::string("damaged: ") + check.problem());
  if (check.size() != payload.size())
    return refuse("damaged: " + std::to_string(payload.size()) + " bytes of state, its contents " + std::to_string(check.size()));
  auto read = detail::StateArchive::reading(payload);
  visitState(read, *this);
  assert(read.ok());
  return {};
}

}  // namespace eemc
