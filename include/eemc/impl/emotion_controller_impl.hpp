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
  MutablePoseSpans out{outTranslations, outRotations};
  return update(PoseSpans{translations, rotations}, dt, out);
}

template <HumanoidSkeleton S>
template <PoseReader In, class Out>
requires PoseWriter<std::remove_cvref_t<Out>> Status EmotionController<S>::update(const In& in, double dt, Out&& out) {
  if (movedFrom())
    return makeError(ErrorCode::kInvalidArgument, "EmotionController::update: this controller was moved from (assign it one made by create())");
  const int n = SkeletonTraits<S>::jointCount(*skeleton_);
  if (out.jointCount() != n)
    return makeError(ErrorCode::kInvalidArgument,
                     "EmotionController::update: the output must have one entry per joint (" + std::to_string(n) + "), has " +
                         (out.jointCount() < 0 ? std::string("translations and rotations of different counts") : std::to_string(out.jointCount())));
  auto rejectWithLastGood = [&](Error e, bool inputValid) {
    if (haveGood_) {
      writeShown(in, inputValid, edited_.translations, edited_.rotations, true, out);
    }
    return Status(std::move(e));
  };
  // A far frame on the game's pose: straight into the output when that is the pose itself in EEMC's own
  // layout; else through farShown_, since the delta and the weights read the input again.
  auto showFarOn = [&](double step) {
    if constexpr (std::is_same_v<In, PoseSpans> && std::is_same_v<std::remove_cvref_t<Out>, MutablePoseSpans>) {
      if (output_ == PoseOutput::kPose && weights_.empty()) return showFar(in.translations, in.rotations, out.translations, out.rotations, step);
    }
    for (int j = 0; j < n; ++j) {
      farShown_.translations[static_cast<std::size_t>(j)] = in.translation(j);
      farShown_.rotations[static_cast<std::size_t>(j)] = in.rotation(j);
    }
    showFar(farShown_.translations, farShown_.rotations, farShown_.translations, farShown_.rotations, step);
    writeShown(in, true, farShown_.translations, farShown_.rotations, false, out);
  };
  Status valid;
  if constexpr (std::is_same_v<In, PoseSpans>)
    valid = validatePose(*skeleton_, in.translations, in.rotations);  // its own message: the two counts
  else
    valid = validatePose(*skeleton_, in);
  if (!valid) return rejectWithLastGood(valid.error(), false);
  if (haveGood_ && !(dt == 0.0 || (dt >= kLmaMinStep && dt <= kMaxHitchSeconds)))
    return rejectWithLastGood(makeError(ErrorCode::kInvalidArgument,
                                        "EmotionController::update: dt must be 0 (a pause) or between 1e-5 s and an hour, got " + std::to_string(dt)),
                              true);
  if (haveGood_ && dt == 0.0) {
    report_ = FrameReport{};
    report_.held = true;
    report_.blend = blend_.progress();
    followRoot(in.translation(0), true);
    if (shownFar_)  // far frames keep no pose of their own: the same row, held, on this one
      showFarOn(0.0);
    else
      writeShown(in, true, edited_.translations, edited_.rotations, true, out);
    return {};
  }
  followRoot(in.translation(0), false);
  // Far frames need a cache that holds the edit shown: while the rules fade out (entering from kFull),
  // an edit blends toward another, or the bins refill after either, kFar solves every frame as kMiddle.
  const bool far = level_ == DetailLevel::kFar && haveGood_ && (ruleWeight_ <= 0.0 || !expressionActive()) && blend_.progress() >= 1.0 &&
                   farFilled_ == kFarPhaseBins;
  const double frameStep = std::min(dt, kMaxFrameStep);
  // While the fit still needs baseline keyframes, a far character solves often enough for the
  // extractor (at most kLmaMaxStep apart); otherwise every kFarRefreshFrames frames. A frame due to
  // show the cached edit on its pose does, unless an edit arrives on it: then it solves (a refresh) and
  // the transition starts with it.
  bool arrived = false;
  if (far && farCountdown_ > 0 && !(farRecordDue_ && farElapsed_ + frameStep > kLmaMaxStep)) {
    const bool edited = report_.edited;  // of the last solve, which the cache carries
    report_ = FrameReport{};
    report_.edited = edited;
    arrived = runSynthesisStage();
    if (!arrived) {
      --farCountdown_;
      farElapsed_ += frameStep;
      farOffsetAge_ = std::min(kDetailFadeSeconds, farOffsetAge_ + frameStep);
      report_.timeStep = frameStep;
      report_.blend = blend_.progress();
      report_.layered = true;
      showFarOn(frameStep);
      shownFar_ = true;
      return {};
    }
  }
  // A far solve advances by all the time since the last one: its clocks (transitions, fades, the gait
  // phase) follow real time.
  const double step = haveGood_ ? (far ? farElapsed_ + frameStep : frameStep) : 0.0;
  farElapsed_ = 0.0;
  // The edit's source changes: after far frames (the cache), or at a far solve that drops the rules.
  // A solve after far frames that leaves them (kFar left, or an edit starts to blend): the shown edit
  // moves from the cache's to the solve's through the offset. A refresh moves the edit by less than its
  // own frame-to-frame change (tested) and shows its solve as it is.
  const bool switching = haveGood_ && shownFar_ && !far;

  readWorking(in);
  std::copy(edited_.translations.begin(), edited_.translations.end(), layerBase_.translations.begin());
  std::copy(edited_.rotations.begin(), edited_.rotations.end(), layerBase_.rotations.begin());
  // The gait phase saw the far frames up to its last sample: it advances by the rest and this frame's step.
  observeBaseline(step, (far ? frameStep : step) + farPhasePending_);
  farPhasePending_ = 0.0;
  if (switching) {  // what the far frames would show now
    farOffsetAge_ = std::min(kDetailFadeSeconds, farOffsetAge_ + frameStep);
    farPhase_ = expression_.gaitPhase().phase;
    keepShown();
  }

  report_ = FrameReport{};
  // An edit that arrives at a far frame solves it (a refresh) and starts its transition now, not at the
  // last solve nor a frame late.
  blend_.advance(arrived || runSynthesisStage() ? frameStep : step);
  {  // the rules' share of the edit follows the level: beside the layer none below kFull
    const double to = level_ == DetailLevel::kFull || !expressionActive() ? 1.0 : 0.0;
    const double rate = step / kDetailFadeSeconds;
    ruleWeight_ = to > ruleWeight_ ? std::min(to, ruleWeight_ + rate) : std::max(to, ruleWeight_ - rate);
  }
  report_.timeStep = step;
  report_.blend = blend_.progress();
  applyEdit(step);
  if (!expressionActive()) captureFar(layerBase_, edited_);  // the rules' solve is what far frames show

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
  if (switching)
    startOffset();
  else if (haveGood_)
    farOffsetAge_ = std::min(kDetailFadeSeconds, farOffsetAge_ + step);
  applyOffset();
  farPhase_ = expression_.gaitPhase().phase;
  if (far) farCountdown_ = farCountdown_ < 0 ? farSlot_ : kFarRefreshFrames - 1;  // entering: the slot staggers the crowd
  farRecordDue_ = synthesis_.baselineKeyframes() < settings_.synthesis.minBaselineKeyframes;
  shownFar_ = false;
  writeShown(in, true, edited_.translations, edited_.rotations, true, out);
  haveGood_ = true;
  return {};
}

template <HumanoidSkeleton S>
template <class In, class Out>
void EmotionController<S>::writeShown(const In& in, bool inputValid, std::span<const Vec3> t, std::span<const Quat> r, bool working, Out& out) const {
  const bool weighted = !weights_.empty(), delta = output_ == PoseOutput::kDelta;
  for (int j = 0; j < static_cast<int>(r.size()); ++j) {
    const auto k = static_cast<std::size_t>(j);
    Vec3 shownT = t[k];
    Quat shownR = r[k];
    if (working) work_.convertJoint(shownT, shownR);
    if (!inputValid) {  // a refused pose: nothing to weigh against, and no change to layer on it
      if (delta) shownT = Vec3(0.0), shownR = Quat(1, 0, 0, 0);
    } else if (weighted || delta) {
      const Vec3 inT = in.translation(j);
      const Quat inR = in.rotation(j);
      if (weighted) {
        const double w = weights_[k];
        if (w == 0.0)  // exactly the input, not a slerp's rounding of it
          shownT = inT, shownR = inR;
        else if (w < 1.0)
          shownT = inT + w * (shownT - inT), shownR = glm::slerp(inR, shownR, w);
      }
      if (delta) {  // the input normalised: d * input is the shown rotation for an input a float's rounding off unit length
        shownT -= inT;
        shownR = shownR * glm::conjugate(glm::normalize(inR));
      }
    }
    out.set(j, shownT, shownR);
  }
}

template <HumanoidSkeleton S>
void EmotionController<S>::followRoot(const Vec3& root, bool paused) {
  if (paused) {
    rootStep_ = Vec3(0.0);
    return;
  }
  rootStep_ = rootStarted_ ? root - rootLast_ : Vec3(0.0);
  rootStep_[static_cast<int>(SkeletonTraits<S>::upAxis(*skeleton_))] = 0.0;  // over the ground: the bob stays in the pose
  rootLast_ = root;
  rootStarted_ = true;
}

template <HumanoidSkeleton S>
Status EmotionController<S>::setJointWeights(std::span<const float> weights) {
  if (movedFrom())
    return makeError(ErrorCode::kInvalidArgument,
                     "EmotionController::setJointWeights: this controller was moved from (assign it one made by create())");
  const int n = SkeletonTraits<S>::jointCount(*skeleton_);
  if (static_cast<int>(weights.size()) != n)
    return makeError(ErrorCode::kInvalidArgument, "setJointWeights: " + std::to_string(weights.size()) + " weights for a skeleton of " +
                                                      std::to_string(n) + " joints (one per joint)");
  for (int j = 0; j < n; ++j) {
    const float w = weights[static_cast<std::size_t>(j)];
    if (!(w >= 0.0f && w <= 1.0f))
      return makeError(ErrorCode::kInvalidArgument, "setJointWeights: " + detail::jointLabel(*skeleton_, j) + " has weight " +
                                                        detail::shortestNumber(static_cast<double>(w)) + "; a weight must be finite and in [0, 1]");
  }
  weights_.assign(weights.begin(), weights.end());
  return {};
}

template <HumanoidSkeleton S>
bool EmotionController<S>::runSynthesisStage() {
  if (!synthesis_.stageDue()) return false;
  if (!settings_.synthesisBudget || settings_.synthesisBudget->take(synthesis_.nextStageCost())) {
    if (auto done = synthesis_.step()) {
      blend_.begin(done);
      return true;
    }
  } else {
    report_.synthesisDeferred = true;
  }
  return false;
}

namespace detail::far_cache {
inline Quat rotationOf(const std::array<float, 8>& c) { return Quat(c[0], c[1], c[2], c[3]); }
inline Vec3 translationOf(const std::array<float, 8>& c) { return Vec3(c[4], c[5], c[6]); }
inline std::array<float, 8> change(const Quat& r, const Vec3& t) {
  return {static_cast<float>(r.w), static_cast<float>(r.x), static_cast<float>(r.y), static_cast<float>(r.z),
          static_cast<float>(t.x), static_cast<float>(t.y), static_cast<float>(t.z), 0.0f};
}
inline constexpr std::array<float, 8> kNoChange{1, 0, 0, 0, 0, 0, 0, 0};
inline constexpr std::array<std::int16_t, 8> kNoSample{32767, 0, 0, 0, 0, 0, 0, 0};
inline constexpr float kSampleScale = 32767.0f;
inline std::int16_t fixedPoint(double v) {  // to nearest, halves away from zero (std::lround is a library call)
  const double x = std::clamp(v, -1.0, 1.0) * kSampleScale;
  return static_cast<std::int16_t>(x + (x < 0.0 ? -0.5 : 0.5));
}
// A joint's change in 16-bit fixed point; the rotation with w >= 0 (the same rotation), the
// translation in units of `unit`.
inline std::array<std::int16_t, 8> sample(const Quat& r, const Vec3& t, float unit) {
  const double s = r.w < 0.0 ? -1.0 : 1.0, u = static_cast<double>(unit) * kSampleScale;
  return {fixedPoint(s * r.w), fixedPoint(s * r.x), fixedPoint(s * r.y), fixedPoint(s * r.z),
          fixedPoint(t.x / u), fixedPoint(t.y / u), fixedPoint(t.z / u), 0};
}
// a + w (b - a), the rotations the shorter way round (normalised by the caller).
inline std::array<float, 4> mixRotation(const float* a, const float* b, float w) {
  const float sign = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] < 0.0f ? -1.0f : 1.0f;
  return {a[0] + w * (sign * b[0] - a[0]), a[1] + w * (sign * b[1] - a[1]), a[2] + w * (sign * b[2] - a[2]), a[3] + w * (sign * b[3] - a[3])};
}
}  // namespace detail::far_cache

template <HumanoidSkeleton S>
typename EmotionController<S>::FarLookup EmotionController<S>::farLookup(double phase) const {
  // The filled bins nearest before and after the phase, round the stride.
  FarLookup at;
  if (farFilled_ == kFarPhaseBins) {  // every bin filled, as far frames have them: the phase's own bin and a neighbour
    const int b = std::min(kFarPhaseBins - 1, static_cast<int>(phase * kFarPhaseBins));
    const double p = farBinPhase_[static_cast<std::size_t>(b)];
    if (p == phase) return {b, b, 0.0f};
    const int other = p < phase ? (b + 1) % kFarPhaseBins : (b + kFarPhaseBins - 1) % kFarPhaseBins;
    const double q = farBinPhase_[static_cast<std::size_t>(other)];
    const int lo = p < phase ? b : other, hi = p < phase ? other : b;
    const double pl = p < phase ? p : q, ph = p < phase ? q : p;
    double back = phase - pl, ahead = ph - phase;
    if (back < 0.0) back += 1.0;  // round the stride
    if (ahead < 0.0) ahead += 1.0;
    return {lo, hi, static_cast<float>(back / (back + ahead))};
  }
  double back = 2.0, ahead = 2.0;
  for (int k = 0; k < kFarPhaseBins; ++k) {
    const double p = farBinPhase_[static_cast<std::size_t>(k)];
    if (p < 0.0) continue;
    double d = p - phase;  // forward distance in [0, 1)
    if (d < 0.0) d += 1.0;
    if (d == 0.0) return {k, k, 0.0f};
    if (d < ahead) ahead = d, at.hi = k;
    if (1.0 - d < back) back = 1.0 - d, at.lo = k;
  }
  if (at.lo == at.hi) return at;  // one bin (or none) filled
  at.w = static_cast<float>(back / (back + ahead));
  return at;
}

template <HumanoidSkeleton S>
inline void EmotionController<S>::farChange(std::size_t j, std::size_t slot, const FarLookup& at, float offsetWeight, Quat& r, Vec3& t) const {
  using namespace detail::far_cache;
  const std::uint8_t flags = farFlags_[j];
  std::array<float, 4> q{1, 0, 0, 0};
  std::array<float, 3> d{0, 0, 0};
  if ((flags & kFarMoved) && at.lo >= 0) {  // the rotation in fixed point's scale: the normalisation below removes it
    const FarSample& a = farBins_[static_cast<std::size_t>(at.lo) * farFlags_.size() + slot];
    const FarSample& b = farBins_[static_cast<std::size_t>(at.hi) * farFlags_.size() + slot];
    auto f = [](std::int16_t v) { return static_cast<float>(v); };
    const std::array<float, 4> fa{f(a[0]), f(a[1]), f(a[2]), f(a[3])}, fb{f(b[0]), f(b[1]), f(b[2]), f(b[3])};
    q = mixRotation(fa.data(), fb.data(), at.w);
    for (std::size_t i = 0; i < 3; ++i) d[i] = (static_cast<float>(a[4 + i]) + at.w * static_cast<float>(b[4 + i] - a[4 + i])) * farUnit_;
  }
  if ((flags & kFarOffset) && offsetWeight > 0.0f) {  // nlerp(identity, offset, weight), on the left
    const FarChange& o = farOffset_[j];
    const std::array<float, 4> none{1, 0, 0, 0};
    const std::array<float, 4> m = mixRotation(none.data(), o.data(), offsetWeight);
    q = {m[0] * q[0] - m[1] * q[1] - m[2] * q[2] - m[3] * q[3], m[0] * q[1] + m[1] * q[0] + m[2] * q[3] - m[3] * q[2],
         m[0] * q[2] - m[1] * q[3] + m[2] * q[0] + m[3] * q[1], m[0] * q[3] + m[1] * q[2] - m[2] * q[1] + m[3] * q[0]};
    for (std::size_t i = 0; i < 3; ++i) d[i] += offsetWeight * o[4 + i];
  }
  const float inverseNorm = 1.0f / std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);  // a mix of unit changes is shorter
  r = Quat(q[0] * inverseNorm, q[1] * inverseNorm, q[2] * inverseNorm, q[3] * inverseNorm);
  t = Vec3(d[0], d[1], d[2]);
}

template <HumanoidSkeleton S>
void EmotionController<S>::captureFar(const Pose& base, const Pose& pose) {
  using namespace detail::far_cache;
  const double phase = expression_.gaitPhase().phase;
  const int b = std::min(kFarPhaseBins - 1, static_cast<int>(phase * kFarPhaseBins));
  // A steady edit changes little within a bin: its first frame there stands for the rest.
  const bool blending = blend_.progress() < 1.0;
  if (!blending && b == farLastBin_) return;
  farLastBin_ = blending ? -1 : b;
  // While the edit blends toward another, the other phases' bins hold an older mix: only this sample is current.
  if (blending) farBinPhase_.fill(-1.0f);
  // A joint the edit starts to move takes a place in the runs: the other bins, laid out without it
  // (and saying it does not move), start over. A joint the edit leaves as it was gets no change at all
  // (not q q* rounded) and no place, so far frames skip it.
  auto still = [&](std::size_t j) { return pose.rotations[j] == base.rotations[j] && pose.translations[j] == base.translations[j]; };
  bool grew = false;
  for (std::size_t j = 0; j < farFlags_.size(); ++j)
    if (!(farFlags_[j] & kFarMoved) && !still(j)) {
      farFlags_[j] |= kFarMoved;
      grew = true;
    }
  if (grew) farBinPhase_.fill(-1.0f);
  farBinPhase_[static_cast<std::size_t>(b)] = static_cast<float>(phase);
  farFilled_ = static_cast<int>(std::count_if(farBinPhase_.begin(), farBinPhase_.end(), [](float p) { return p >= 0.0f; }));
  FarSample* run = farBins_.data() + static_cast<std::size_t>(b) * farFlags_.size();
  for (std::size_t j = 0; j < farFlags_.size(); ++j) {
    if (!(farFlags_[j] & kFarMoved)) continue;
    *run++ =
        still(j) ? kNoSample : sample(pose.rotations[j] * glm::conjugate(base.rotations[j]), pose.translations[j] - base.translations[j], farUnit_);
  }
}

template <HumanoidSkeleton S>
void EmotionController<S>::showFar(std::span<const Vec3> translations, std::span<const Quat> rotations, std::span<Vec3> outT, std::span<Quat> outR,
                                   double step) {
  auto apply = [&](std::span<const Vec3> inT, std::span<const Quat> inR, std::span<Vec3> toT, std::span<Quat> toR) {
    // The far phase runs on at the stride rate and, at each of the gait phase's samples, takes
    // kFarPhasePull of its difference from it: a sample's correction spreads over frames instead of
    // showing as a step.
    if (step > 0.0) {
      const bool sampled = farCountdown_ % kFarPhaseFrames == 0;
      if (sampled) {  // the pelvis's and ankles' chains only, the heading of the last solve
        PerRole<Vec3> roles{};
        for (std::size_t c = 0; c < farChainEnds_.size(); ++c) {  // leaf to root: t_root + q_root (... (t_parent + q_parent t_end))
          int j = farChainEnds_[c];
          Vec3 p = inT[static_cast<std::size_t>(j)];
          for (j = SkeletonTraits<Rig>::parent(rig(), j); j >= 0; j = SkeletonTraits<Rig>::parent(rig(), j))
            p = inT[static_cast<std::size_t>(j)] + inR[static_cast<std::size_t>(j)] * p;
          roles[index(kFarChainRoles[c])] = farCanonical_.toCanonical(p);
        }
        expression_.observe(roles, heading_, farPhasePending_ + step);
        farPhasePending_ = 0.0;
      } else {
        farPhasePending_ += step;
      }
      const GaitPhase& g = expression_.gaitPhase();
      farPhase_ += step / g.strideSeconds;
      if (sampled) {
        double error = g.phase - farPhase_;
        error -= std::floor(error + 0.5);  // the shorter way round the stride
        farPhase_ += kFarPhasePull * error;
      }
      farPhase_ -= std::floor(farPhase_);
    }
    const FarLookup at = farLookup(farPhase_);
    const float w = offsetWeight();
    for (std::size_t j = 0, slot = 0; j < inR.size(); ++j) {
      const std::uint8_t flags = farFlags_[j];
      if (!flags) {
        toR[j] = inR[j];
        toT[j] = inT[j];
        continue;
      }
      Quat r;
      Vec3 t;
      farChange(j, slot, at, w, r, t);
      if (flags & kFarMoved) ++slot;
      toR[j] = r * inR[j];  // both unit: the product is, to float precision
      toT[j] = inT[j] + t;
    }
  };
  if (work_.mirrors()) {  // the cache is in the working (right-handed) frame
    convertPose(translations, rotations, layerBase_.translations, layerBase_.rotations);
    apply(layerBase_.translations, layerBase_.rotations, layerBase_.translations, layerBase_.rotations);
    convertPose(layerBase_.translations, layerBase_.rotations, outT, outR);
  } else {
    apply(translations, rotations, outT, outR);
  }
}

template <HumanoidSkeleton S>
void EmotionController<S>::keepShown() {
  using namespace detail::far_cache;
  const FarLookup at = farLookup(farPhase_);
  const float w = offsetWeight();
  for (std::size_t j = 0, slot = 0; j < farFlags_.size(); ++j) {
    Quat r;
    Vec3 t;
    farChange(j, slot, at, w, r, t);
    farOffset_[j] = farFlags_[j] ? change(r, t) : kNoChange;
    if (farFlags_[j] & kFarMoved) ++slot;
  }
}

template <HumanoidSkeleton S>
void EmotionController<S>::startOffset() {
  using namespace detail::far_cache;
  for (std::size_t j = 0; j < farFlags_.size(); ++j) {
    const bool still = edited_.rotations[j] == layerBase_.rotations[j] && edited_.translations[j] == layerBase_.translations[j];
    if (still && farOffset_[j] == kNoChange) {  // no change shown before or now: none to fade
      farFlags_[j] &= static_cast<std::uint8_t>(~kFarOffset);
      continue;
    }
    const Quat now = edited_.rotations[j] * glm::conjugate(layerBase_.rotations[j]);
    const Vec3 nowT = edited_.translations[j] - layerBase_.translations[j];
    farOffset_[j] = change(glm::normalize(rotationOf(farOffset_[j]) * glm::conjugate(now)), translationOf(farOffset_[j]) - nowT);
    farFlags_[j] |= kFarOffset;
  }
  farOffsetAge_ = 0.0;
}

template <HumanoidSkeleton S>
void EmotionController<S>::applyOffset() {
  const float w = offsetWeight();
  if (!(w > 0.0f)) {
    for (std::uint8_t& f : farFlags_) f &= static_cast<std::uint8_t>(~kFarOffset);
    return;
  }
  const FarLookup none;
  for (std::size_t j = 0; j < farFlags_.size(); ++j) {
    if (!(farFlags_[j] & kFarOffset)) continue;
    const std::uint8_t flags = farFlags_[j];
    farFlags_[j] = kFarOffset;  // the offset alone
    Quat r;
    Vec3 t;
    farChange(j, 0, none, w, r, t);  // no bins read: no place needed
    farFlags_[j] = flags;
    edited_.rotations[j] = glm::normalize(r * edited_.rotations[j]);
    edited_.translations[j] += t;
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
  farShown_ = Pose(n);
  farBinPhase_.fill(-1.0f);
  farBins_.assign(static_cast<std::size_t>(n) * kFarPhaseBins, detail::far_cache::kNoSample);
  farUnit_ = static_cast<float>(kFarReach * ik_->bodyScale() / detail::far_cache::kSampleScale);
  farOffset_.assign(static_cast<std::size_t>(n), detail::far_cache::kNoChange);
  farFlags_.assign(static_cast<std::size_t>(n), 0);
  for (std::size_t c = 0; c < kFarChainRoles.size(); ++c) farChainEnds_[c] = SkeletonTraits<Rig>::roleJoint(this->rig(), kFarChainRoles[c]);
  farCanonical_ = canonicalFrameOf(this->rig());
  ikContext_.prepare(*ik_);
}

template <HumanoidSkeleton S>
void EmotionController<S>::observeBaseline(double step, double phaseStep) {
  // Into the IK's own arrays: a solve this frame starts from exactly this pose, so it need not
  // compute them again.
  forwardKinematics(rig(), edited_, ikContext_.worldPos, ikContext_.worldRot);
  canonicalRolePositions(rig(), ikContext_.worldPos, baselineRoles_);
  followHeadingFrame(baselineRoles_, heading_);
  for (std::size_t r = 0; r < kRoleCount; ++r) localRoles_[r] = heading_.toLocal(baselineRoles_[r]);
  effortTracker_.update(localRoles_, baselineRoles_[index(Role::kPelvis)].y, step);
  expression_.observe(baselineRoles_, heading_, phaseStep);
  std::array<Vec3, 3> effectorPos, effectorShift;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t e = i < 2 ? i : 4;  // l_wrist, r_wrist, neck in kEffortRoles
    effectorPos[i] = baselineRoles_[index(kEffortRoles[e])];
    effectorShift[i] = effortTracker_.worldShiftPerUnit(e, heading_);
  }
  // Below kFull beside the layer the edit shown is the layer's alone, which the fit does not touch: once
  // the fit has its minimum of keyframes the record of the baseline pauses (unless the baseline is
  // classified), and resumes from fresh windows at kFull.
  const bool recording = level_ == DetailLevel::kFull || !expressionActive() || settings_.classifyBaseline ||
                         synthesis_.baselineKeyframes() < settings_.synthesis.minBaselineKeyframes;
  if (!recording) {
    baselineRecorded_ = false;
    return;
  }
  // A far solve more than a keyframe after the last, or the first frame after a pause of the record:
  // the features' windows start over (the extractor takes at most kLmaMaxStep), while the clocks above
  // took the whole step.
  if (step > kLmaMaxStep || !baselineRecorded_) baseline_.restartFeatures();
  baselineRecorded_ = true;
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
  if (layered) captureFar(layerBase_, edited_);  // the layer's edit alone: what a far solve shows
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
