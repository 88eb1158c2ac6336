#pragma once
// Offline restyling of a whole clip (what `eemc edit` and examples/restyle do): one pass records and
// classifies the baseline, synthesis runs to completion, a second pass applies the full edit from
// the first frame and classifies the result.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include <eemc/bvh.hpp>
#include <eemc/emotion_controller.hpp>

namespace eemc {

struct RestyleResult {
  BvhClip clip;                  // same hierarchy, channel layout, frame count and frame time
  Pad before, after;             // clip-final PAD of the baseline and of the edit
  RuleCoefficients coefficients = kNeutralCoefficients;
  double effort = 1.0;           // the effort extension's coefficient (1 when it is off)
  // How far the IK left its targets (out of reach, or softened near full extension), metres.
  double maxIkResidual = 0.0, meanIkResidual = 0.0;
  int hingeViolations = 0;
  double meanIkIterations = 0.0;  // the spine solve's, per frame
  int handsKeptOut = 0;           // frames where a wrist target was moved out of the body
  int turnsLimited = 0;           // frames where the continuity limit cut some joint's turn
  double synthesisMs = 0.0, frameUs = 0.0;
  TempoSuggestion tempo;          // what the edit suggests for the clip's timing (retimeClip applies it)
};

inline Result<RestyleResult> restyleClip(const BvhClip& clip, std::shared_ptr<const ModelBundle> models, const Pad& target,
                                         ControllerSettings settings = {}) {
  using Clock = std::chrono::steady_clock;
  const Skeleton& skel = clip.skeleton;
  const double keyframes = clip.duration() * 6.0;
  settings.baselineCapacity = static_cast<int>(keyframes) + 2;  // the fit sees every keyframe of the clip
  settings.minBaselineKeyframes = std::max(1, std::min(6, static_cast<int>(keyframes)));
  auto ctl = EmotionController<Skeleton>::create(skel, std::move(models), settings);
  if (!ctl) return ctl.error();
  if (!isValidPad(target)) return makeError(ErrorCode::kInvalidArgument, "restyle: every PAD axis must be a finite number in [-1, 1]");

  Pose pose(skel.jointCount()), edited(skel.jointCount());
  auto frameError = [](int f, const Error& e) { return Error{e.code, "frame " + std::to_string(f) + ": " + e.message}; };
  for (int f = 0; f < clip.frameCount; ++f) {
    clip.poseInto(f, pose);
    if (auto st = ctl->update(pose, clip.frameTime, edited); !st) return frameError(f, st.error());
  }
  RestyleResult out;
  out.before = ctl->baselineClipFinal();
  const auto t0 = Clock::now();
  if (auto st = ctl->setTargetPAD(target); !st) return st.error();
  if (auto st = ctl->finishSynthesis(); !st) return st.error();
  out.synthesisMs = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  ctl->completeTransition();
  ctl->resetStream();

  out.clip = clip;
  double sumIk = 0.0;
  const auto t1 = Clock::now();
  for (int f = 0; f < clip.frameCount; ++f) {
    clip.poseInto(f, pose);
    if (auto st = ctl->update(pose, clip.frameTime, edited); !st) return frameError(f, st.error());
    out.clip.setFrameFromPose(f, edited);
    const BodyIkReport& ik = ctl->lastFrame().ik;
    const double residual = std::max(ik.maxError, ik.maxShortfall);
    out.maxIkResidual = std::max(out.maxIkResidual, residual);
    sumIk += residual;
    out.meanIkIterations += ik.spineIterations;
    out.hingeViolations += ik.hingeViolations;
    out.handsKeptOut += ik.keptOut > 0;
    out.turnsLimited += ik.rateLimited > 0;
  }
  out.frameUs = std::chrono::duration<double, std::micro>(Clock::now() - t1).count() / std::max(1, clip.frameCount);
  out.meanIkResidual = sumIk / std::max(1, clip.frameCount);
  out.meanIkIterations /= std::max(1, clip.frameCount);
  out.after = ctl->clipFinal();
  out.tempo = ctl->suggestedTempo();
  out.coefficients = ctl->coefficients();
  out.effort = ctl->effort();
  return out;
}

// The clip played `rate` times as fast (below 1: slower), resampled at its own frame time: positions
// interpolated linearly, rotations by slerp. Cadence and speed change by `rate`, step length does not.
// Changes the clip's duration and the root's speed, so it is an option for offline use, never implied.
inline Result<BvhClip> retimeClip(const BvhClip& clip, double rate) {
  if (!(rate >= 0.1 && rate <= 10.0)) return makeError(ErrorCode::kInvalidArgument, "retime: the rate must be in [0.1, 10], got " + std::to_string(rate));
  if (clip.frameCount < 2) return clip;
  const Skeleton& s = clip.skeleton;
  const int frames = static_cast<int>(std::floor(static_cast<double>(clip.frameCount - 1) / rate)) + 1;
  BvhClip out = clip;
  out.frameCount = frames;
  out.values.assign(static_cast<std::size_t>(frames) * static_cast<std::size_t>(s.channelCount()), 0.0);
  Pose a(s.jointCount()), b(s.jointCount()), p(s.jointCount());
  for (int i = 0; i < frames; ++i) {
    const double t = std::min(static_cast<double>(clip.frameCount - 1), i * rate);
    const int f0 = std::min(clip.frameCount - 2, static_cast<int>(std::floor(t)));
    const double w = t - f0;
    clip.poseInto(f0, a);
    clip.poseInto(f0 + 1, b);
    for (int j = 0; j < s.jointCount(); ++j) {
      const auto k = static_cast<std::size_t>(j);
      p.translations[k] = a.translations[k] + w * (b.translations[k] - a.translations[k]);
      p.rotations[k] = glm::slerp(a.rotations[k], b.rotations[k], w);
    }
    out.setFrameFromPose(i, p);
  }
  return out;
}

}  // namespace eemc
