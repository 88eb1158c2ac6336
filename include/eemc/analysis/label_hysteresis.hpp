#pragma once
// The nearest emotion and "sure" with hysteresis, for a game that branches on them: a reading that
// wanders along the boundary between two emotions (or around the sure threshold) would otherwise flip
// the game's state every keyframe. The held emotion changes only when another one is nearer than it by
// kLabelSwitchMargin; once sure, a reading stays sure until its margin falls below kSureReleaseMargin.
// Emotions are display names: labels sharing one ("Happy" from two datasets) count as one.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <string_view>
#include <type_traits>

#include <eemc/core/pad.hpp>
#include <eemc/models/emotion_labels.hpp>

namespace eemc {

// A finished reading whose label margin is at least this is "sure". On the clips the classifier never
// saw (models/REPORT.md, live readings and their label margin, after every training run) 98.6 % of
// such readings name the right emotion, and 65 % of all readings are sure. Lower margins are right
// often enough with the shipped classifier (0.10: 97.9 %) but fell short of 95 % with an earlier one
// (0.20: 94.9 %), so the threshold keeps room for a retrain.
inline constexpr double kSureLabelMargin = 0.25;

// PAD units: about the spread of the live estimate's ten keyframe predictions on a steady walk (RMS
// 0.01-0.06 on six of the actors' neutral walks, `eemc classify --json`'s live_end.spread), so noise alone
// does not switch the emotion.
inline constexpr double kLabelSwitchMargin = 0.05;
// Below kSureLabelMargin (0.25), so a reading at the threshold does not toggle.
inline constexpr double kSureReleaseMargin = 0.20;

class LabelHysteresis {
 public:
  // One reading: its PAD and whether it is finished (a full live window). Returns the held label.
  const EmotionLabel* update(const Pad& live, bool finished) {
    const NearestLabel nearest = nearestEmotionLabel(live);
    if (!held_ || nearest.label->display == held_->display || distanceToEmotion(live, held_->display) - nearest.distance > kLabelSwitchMargin) {
      if (held_ && nearest.label->display != held_->display) sure_ = false;  // a new emotion earns sure afresh
      held_ = nearest.label;
    }
    const bool heldIsNearest = nearest.label->display == held_->display;
    const double margin = heldIsNearest ? labelMargin(live, nearest) : 0.0;
    sure_ = finished && heldIsNearest && margin >= (sure_ ? kSureReleaseMargin : kSureLabelMargin);
    return held_;
  }
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    // The held label as its index in kEmotionLabels (-1: none): a pointer means nothing in another process.
    std::int64_t held = s.held_ ? static_cast<std::int64_t>(s.held_ - kEmotionLabels.data()) : -1;
    a.bounded(held, -1, static_cast<std::int64_t>(kEmotionLabels.size()) - 1, "the stable label is out of range");
    a(s.sure_);
    if constexpr (!std::is_const_v<Self>)
      if (a.applying() && a.ok()) s.held_ = held < 0 ? nullptr : &kEmotionLabels[static_cast<std::size_t>(held)];
  }
  const EmotionLabel* held() const { return held_; }  // null before the first reading
  bool sure() const { return sure_; }
  void reset() {
    held_ = nullptr;
    sure_ = false;
  }

 private:
  static double distanceToEmotion(const Pad& pad, std::string_view display) {
    double d = std::numeric_limits<double>::infinity();
    for (const EmotionLabel& l : kEmotionLabels)
      if (l.display == display) d = std::min(d, padDistance(pad, l.pad));
    return d;
  }

  const EmotionLabel* held_ = nullptr;
  bool sure_ = false;
};

}  // namespace eemc
