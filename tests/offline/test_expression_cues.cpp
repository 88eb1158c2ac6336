// The cues an animator reads (posture and tempo), measured on a clip, and the gap closure that scores an
// edit between its input and the actor's clip.
#include <cmath>

#include <catch2/catch.hpp>

#include <eemc/offline/expression_cues.hpp>
#include <eemc/offline/sample_motion.hpp>

using namespace eemc;

TEST_CASE("Expression cues: the sample walk's tempo cues are the ones it was made with", "[cues]") {
  SampleWalkOptions o;
  o.seconds = 6.0;
  o.speed = 1.2;
  o.stepPeriod = 1.0;  // two steps a second
  const BvhClip clip = makeSampleWalk(o);
  const ExpressionCues c = measureExpressionCues(clip).value();
  for (double v : c) CHECK(std::isfinite(v));
  CHECK(c[static_cast<std::size_t>(ExpressionCue::kCadence)] == Approx(120.0).epsilon(0.05));
  // Speed and step length in body lengths L: speed x stride time / 2 steps.
  const double speedL = c[static_cast<std::size_t>(ExpressionCue::kSpeed)];
  CHECK(c[static_cast<std::size_t>(ExpressionCue::kStepLength)] == Approx(speedL * 0.5).epsilon(0.05));
  CHECK(kExpressionCues.size() == kExpressionCueCount);
}

TEST_CASE("Expression cues: gap closure is 1 on the actor, 0 on the input, negative away from it", "[cues]") {
  ExpressionCues input{}, actor{};
  for (std::size_t i = 0; i < kExpressionCueCount; ++i) actor[i] = 4.0 * kExpressionCues[i].threshold;  // every gap noticeable
  actor[0] = 0.5 * kExpressionCues[0].threshold;                                                        // except one, which does not count
  CHECK(gapClosure(input, actor, actor, 0, kPostureCueCount).mean == Approx(1.0));
  const GapClosure none = gapClosure(input, input, actor, 0, kPostureCueCount);
  CHECK(none.mean == Approx(0.0));
  CHECK(none.cues == static_cast<int>(kPostureCueCount) - 1);
  CHECK(std::isnan(none.perCue[0]));
  ExpressionCues half{}, away{};
  for (std::size_t i = 0; i < kExpressionCueCount; ++i) half[i] = 0.5 * actor[i], away[i] = -actor[i];
  CHECK(gapClosure(input, half, actor, 0, kPostureCueCount).mean == Approx(0.5));
  CHECK(gapClosure(input, away, actor, 0, kPostureCueCount).mean == Approx(-1.0));  // clamped at -1
  CHECK(gapClosure(input, actor, actor, kPostureCueCount, kExpressionCueCount).cues == 3);
}
