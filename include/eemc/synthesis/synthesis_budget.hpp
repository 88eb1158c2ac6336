#pragma once
// SynthesisBudget: how much synthesis work a crowd runs in one frame, in microseconds. A controller given
// a target synthesises its edit over several frames, one stage per update() (the generator, then one
// coefficient fit per stage, then the effort: edit_synthesis.hpp), each some tens of microseconds. A
// thousand characters switching emotion in one frame would run a thousand stages in each of the next
// frames; a budget shared by the crowd (ControllerSettings::synthesisBudget) caps the work, and the
// characters whose stage found too little left wait for a later frame.
//
// A stage is charged what it is estimated to cost (EditSynthesis::nextStageCost(): microseconds on the
// machine of docs/performance.md, from the stage's kind and the baseline keyframes it fits against), not
// what a clock says, so which frame an edit arrives on repeats exactly from run to run. Characters updated
// first take first. A stage dearer than the whole frame's budget still runs, alone, on a frame nobody has
// taken from yet: a budget never starves a crowd. take() is thread-safe: a crowd may update on several
// threads.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>

namespace eemc {

class SynthesisBudget {
 public:
  // The smallest budget: a non-finite or smaller request gets this.
  static constexpr double kMinMicrosecondsPerFrame = 1.0;

  explicit SynthesisBudget(double microsecondsPerFrame) : perFrame_(toNanoseconds(microsecondsPerFrame)), left_(perFrame_) {}
  SynthesisBudget(const SynthesisBudget&) = delete;
  SynthesisBudget& operator=(const SynthesisBudget&) = delete;

  // Once per game frame, before the crowd's updates.
  void newFrame() { left_.store(perFrame_, std::memory_order_relaxed); }
  // Takes effect at the next newFrame().
  void setMicrosecondsPerFrame(double microseconds) { perFrame_ = toNanoseconds(microseconds); }
  double microsecondsPerFrame() const { return static_cast<double>(perFrame_) * 1e-3; }
  // What this frame has left (0 once spent; a lone stage dearer than the budget leaves 0 too).
  double microsecondsLeft() const { return static_cast<double>(std::max<std::int64_t>(0, left_.load(std::memory_order_relaxed))) * 1e-3; }

  // Charges a stage of `microseconds` when the frame has that much left, or when nothing of the frame is
  // spent yet; false otherwise (the stage waits).
  bool take(double microseconds) {
    const std::int64_t cost = std::max<std::int64_t>(1, toNanoseconds(microseconds, 0.0));
    std::int64_t n = left_.load(std::memory_order_relaxed);
    for (;;) {
      if (n < cost && n != perFrame_) return false;
      if (left_.compare_exchange_weak(n, std::max<std::int64_t>(0, n - cost), std::memory_order_relaxed)) return true;
    }
  }

 private:
  static std::int64_t toNanoseconds(double microseconds, double least = kMinMicrosecondsPerFrame) {
    if (!std::isfinite(microseconds)) microseconds = least;
    // Within an int64 of nanoseconds with room to spare: a budget of 1e12 us is a day and a half a frame.
    return static_cast<std::int64_t>(std::llround(std::clamp(microseconds, least, 1e12) * 1e3));
  }
  std::int64_t perFrame_;
  std::atomic<std::int64_t> left_;
};

}  // namespace eemc
