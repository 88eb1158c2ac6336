#pragma once
// SynthesisBudget: how many synthesis stages a crowd runs in one frame. A controller given a target
// synthesises its edit over several frames, one stage per update() (the generator, then one
// coefficient fit per stage: edit_synthesis.hpp), each some tens of microseconds. A thousand characters
// switching emotion in one frame would run a thousand stages in each of the next frames; a budget
// shared by the crowd (ControllerSettings::synthesisBudget) caps that, and the characters whose stage
// found it spent wait for a later frame. Characters updated first take the stages first, so with a
// budget of B stages and N characters switching, the last edit arrives after about S N / B frames, S the
// stages one synthesis takes (EmotionController::synthesisStageCount(): 6 beside the expression layer).
// take() is thread-safe: a crowd may update on several threads.
#include <algorithm>
#include <atomic>

namespace eemc {

class SynthesisBudget {
 public:
  explicit SynthesisBudget(int stagesPerFrame) : perFrame_(std::max(1, stagesPerFrame)), left_(perFrame_) {}
  SynthesisBudget(const SynthesisBudget&) = delete;
  SynthesisBudget& operator=(const SynthesisBudget&) = delete;

  // Once per game frame, before the crowd's updates.
  void newFrame() { left_.store(perFrame_, std::memory_order_relaxed); }
  // Takes effect at the next newFrame(); at least 1.
  void setStagesPerFrame(int stages) { perFrame_ = std::max(1, stages); }
  int stagesPerFrame() const { return perFrame_; }
  int stagesLeft() const { return std::max(0, left_.load(std::memory_order_relaxed)); }

  // One stage, when the frame has any left.
  bool take() {
    int n = left_.load(std::memory_order_relaxed);
    while (n > 0 && !left_.compare_exchange_weak(n, n - 1, std::memory_order_relaxed)) {
    }
    return n > 0;
  }

 private:
  int perFrame_;
  std::atomic<int> left_;
};

}  // namespace eemc
