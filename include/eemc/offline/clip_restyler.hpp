#pragma once
// Offline restyling of a whole clip (what `eemc edit` and examples/restyle do): one pass records and
// classifies the baseline, synthesis runs to completion, a second pass applies the full edit from
// the first frame and classifies the result.
#include <algorithm>
#include <cmath>
#include <memory>

#include <eemc/bvh/bvh.hpp>
#include <eemc/emotion_controller.hpp>
#include <eemc/offline/clip_tempo.hpp>

namespace eemc {

struct RestyleResult {
  BvhClip clip;       // same hierarchy, channel layout, frame count and frame time
  Pad before, after;  // clip-final PAD of the baseline and of the edit
  RuleCoefficients coefficients = kNeutralCoefficients;
  double effort = 1.0;  // the effort extension's coefficient (1 when it is off)
  // How far the IK left its targets (out of reach, or softened near full extension), metres.
  double maxIkResidual = 0.0, meanIkResidual = 0.0;
  int hingeViolations = 0;
  double meanIkIterations = 0.0;  // the spine solve's, per frame
  int handsKeptOut = 0;           // frames where a wrist target was moved out of the body
  int turnsLimited = 0;           // frames where the continuity limit cut some joint's turn
  TempoSuggestion tempo;          // what the edit suggests for the clip's timing (applyTempo applies it)
};

inline Result<RestyleResult> restyleClip(const BvhClip& clip, std::shared_ptr<const ModelBundle> models, const Pad& target,
                                         ControllerSettings settings = {}) {
  const Skeleton& skel = clip.skeleton;
  const double keyframes = clip.duration() * 6.0;
  settings.synthesis.baselineCapacity = static_cast<int>(keyframes) + 2;  // the fit sees every keyframe of the clip
  settings.synthesis.minBaselineKeyframes = std::max(1, std::min(6, static_cast<int>(keyframes)));
  settings.classifyBaseline = true;  // `before`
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
  if (auto st = ctl->setTargetPAD(target); !st) return st.error();
  if (auto st = ctl->finishSynthesis(); !st) return st.error();
  ctl->completeTransition();
  ctl->resetStream();

  out.clip = clip;
  double sumIk = 0.0;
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
  out.meanIkResidual = sumIk / std::max(1, clip.frameCount);
  out.meanIkIterations /= std::max(1, clip.frameCount);
  out.after = ctl->clipFinal();
  out.tempo = ctl->suggestedTempo();
  out.coefficients = ctl->coefficients();
  out.effort = ctl->effort();
  return out;
}

}  // namespace eemc
