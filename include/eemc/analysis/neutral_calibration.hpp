#pragma once
// Reading a character relative to its own neutral locomotion. The shipped classifier learned two
// studios' actors: another character's neutral walk can read as Proud or Tired because of its build,
// its rig or its animator's style, not its emotion. A calibration takes that character's neutral
// reading (the clip-final PAD of a neutral clip, or of a stretch of its stream) and shifts every
// reading (the live and clip-final estimates, after they aggregate their keyframes) by the difference
// between the Neutral label and it, so that the character's own neutral reads Neutral and its other
// moods read relative to it. Use it for characters that are not
// our actors (docs/method.md, "Calibration to a character"); leave it off for captures like ours.
#include <algorithm>
#include <string>

#include <eemc/core/pad.hpp>
#include <eemc/core/result.hpp>
#include <eemc/models/emotion_labels.hpp>

namespace eemc {

struct NeutralCalibration {
  Pad offset{};  // added to each reading, the sum clamped to [-1, 1]

  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.offset);
  }

  // From the character's neutral reading; refused unless it is a valid PAD.
  static Result<NeutralCalibration> fromNeutralReading(const Pad& neutralReading) {
    if (!isValidPad(neutralReading))
      return makeError(ErrorCode::kInvalidArgument, "neutral calibration: the neutral reading must be a finite PAD in [-1, 1], got (" +
                                                        std::to_string(neutralReading.p) + ", " + std::to_string(neutralReading.a) + ", " +
                                                        std::to_string(neutralReading.d) + ")");
    const Pad neutral = findEmotionLabel("neutral")->pad;
    return NeutralCalibration{Pad{neutral.p - neutralReading.p, neutral.a - neutralReading.a, neutral.d - neutralReading.d}};
  }

  Pad apply(const Pad& pad) const {
    auto axis = [](float x, float dx) { return std::clamp(x + dx, -1.0f, 1.0f); };
    return {axis(pad.p, offset.p), axis(pad.a, offset.a), axis(pad.d, offset.d)};
  }
  bool identity() const { return offset == Pad{}; }
};

}  // namespace eemc
