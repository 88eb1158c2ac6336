#pragma once
// Classifies one stream of poses as it plays: LMA features every keyframe, the classifier's PAD for
// each, and the live (last 10 keyframes) and clip-final estimates a game reads. The controller runs
// one on the motion it shows and, when asked to, one on the baseline. Fixed size after construction:
// push() never allocates.
#include <cstdint>

#include <eemc/analysis/feature_context.hpp>
#include <eemc/analysis/label_hysteresis.hpp>
#include <eemc/analysis/lma_feature_extractor.hpp>
#include <eemc/analysis/neutral_calibration.hpp>
#include <eemc/analysis/pad_estimate.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/models/model_bundle.hpp>

namespace eemc {

enum class ClassificationStatus { kStopped, kInProgress, kFinished };

inline const char* toString(ClassificationStatus s) {
  return s == ClassificationStatus::kStopped ? "stopped" : s == ClassificationStatus::kInProgress ? "in progress" : "finished";
}

struct Classification {
  Pad live;                                                      // mean of the last 10 keyframe predictions
  NearestLabel nearest;                                          // closest emotion label to `live`
  ClassificationStatus status = ClassificationStatus::kStopped;  // finished once 10 keyframes are in
  std::int64_t keyframes = 0;                                    // keyframes classified since the stream (re)started
  double labelMargin = 0.0;                                      // labelMargin(live): how much nearer `nearest` is than the next emotion
  double spread = 0.0;                                           // RMS distance of the 10 keyframe predictions from `live`
  bool sure = false;                                             // finished, and labelMargin >= kSureLabelMargin
  // The same two with hysteresis (label_hysteresis.hpp), for a game that branches on them: the emotion
  // changes only when another is clearly nearer, and sure is released only below a lower margin.
  const EmotionLabel* stableLabel = nullptr;  // null until the first keyframe
  bool stableSure = false;
};

class StreamClassifier {
 public:
  // `classifies` = false: features only (no readings, classification() stays stopped); the forests are
  // most of a keyframe's cost, and a stream whose features are all that is used need not pay for them.
  StreamClassifier(const LmaFeatureExtractor& extractor, int contextWindows, bool classifies = true)
      : extractor_(extractor), context_(contextWindows), classifies_(classifies) {
    extractor_.reset();
  }

  // One sample of role positions (canonical frame) dt seconds after the previous one (0 for the first).
  // Returns the keyframe when this sample closed one (its PAD is then in the estimates), else null.
  const LmaKeyframe* push(const PerRole<Vec3>& roles, double dt, const ModelBundle& models) {
    auto closed = extractor_.push(roles, dt);
    if (!closed.ok() || !*closed) return nullptr;
    const LmaKeyframe& kf = extractor_.keyframe();
    if (!classifies_) return &kf;
    context_.add(kf.features);
    const Pad pad = models.classify(kf.features, context_.mean());
    live_.add(pad);
    final_.add(pad);
    stable_.update(calibration_.apply(live_.value()), live_.count() >= LivePadEstimate::kWindow);
    return &kf;
  }

  Classification classification() const {
    Classification c;
    c.keyframes = final_.count();
    c.live = calibration_.apply(live_.value());
    c.nearest = nearestEmotionLabel(c.live);
    c.status = live_.count() == 0 ? ClassificationStatus::kStopped
                                  : (live_.count() < LivePadEstimate::kWindow ? ClassificationStatus::kInProgress : ClassificationStatus::kFinished);
    if (c.status != ClassificationStatus::kStopped) {
      c.labelMargin = labelMargin(c.live, c.nearest);
      c.spread = live_.spread();
    }
    c.sure = c.status == ClassificationStatus::kFinished && c.labelMargin >= kSureLabelMargin;
    c.stableLabel = stable_.held();
    c.stableSure = stable_.sure();
    return c;
  }
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.extractor_, s.context_, s.live_, s.final_, s.stable_, s.calibration_);  // classifies_ is the configuration's
  }
  Pad clipFinal() const { return calibration_.apply(final_.value()); }
  // Readings (live and clip-final, the estimates shifted after they aggregate the keyframes; the stable
  // label from the next keyframe) relative to a character's neutral (neutral_calibration.hpp); a default
  // NeutralCalibration turns it off.
  void setCalibration(const NeutralCalibration& calibration) { calibration_ = calibration; }
  const NeutralCalibration& calibration() const { return calibration_; }
  const LmaFeatureExtractor& extractor() const { return extractor_; }
  bool classifies() const { return classifies_; }
  // After a gap in the samples: the feature windows start over, the estimates keep their history.
  void restartFeatures() { extractor_.reset(); }
  // A new stream (a clip loops): features and estimates start over.
  void reset() {
    extractor_.reset();
    context_.reset();
    live_.reset();
    final_.reset();
    stable_.reset();
  }

 private:
  LmaFeatureExtractor extractor_;
  FeatureContext context_;
  LivePadEstimate live_;
  ClipFinalPad final_;
  LabelHysteresis stable_;
  NeutralCalibration calibration_;
  bool classifies_ = true;
};

}  // namespace eemc
