#pragma once
// A whole clip's reading: its keyframes' features through the classifier, each with the mean of the
// keyframes before it as context, aggregated by the clip-final rule (pad_estimate.hpp). What
// `eemc classify` prints, offline; a game reads a stream with StreamClassifier instead. A calibration
// reads the clip relative to a character's neutral (neutral_calibration.hpp).
#include <eemc/analysis/feature_context.hpp>
#include <eemc/analysis/neutral_calibration.hpp>
#include <eemc/analysis/pad_estimate.hpp>
#include <eemc/bvh/bvh.hpp>
#include <eemc/models/model_bundle.hpp>
#include <eemc/offline/lma_clip_features.hpp>

namespace eemc {

inline Result<Pad> classifyClipFinal(const RoleTrack& track, const ModelBundle& models, const NeutralCalibration& calibration = {}) {
  auto keyframes = extractClipFeatures(track);
  if (!keyframes) return keyframes.error();
  FeatureContext context(models.classifierContextWindows());
  ClipFinalPad final;
  for (const LmaKeyframe& k : *keyframes) {
    context.add(k.features);
    final.add(models.classify(k.features, context.mean()));
  }
  return calibration.apply(final.value());
}

inline Result<Pad> classifyClipFinal(const BvhClip& clip, const ModelBundle& models, const NeutralCalibration& calibration = {}) {
  auto track = roleTrackOf(clip);
  if (!track) return track.error();
  return classifyClipFinal(*track, models, calibration);
}

// The calibration to the character a neutral clip shows (neutral_calibration.hpp).
inline Result<NeutralCalibration> calibrationFromNeutralClip(const BvhClip& neutral, const ModelBundle& models) {
  auto reading = classifyClipFinal(neutral, models);
  if (!reading) return reading.error();
  return NeutralCalibration::fromNeutralReading(*reading);
}

}  // namespace eemc
