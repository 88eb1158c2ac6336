// SynthesisBudget: a crowd's cap on synthesis stages per frame. A budget spends exactly its stages per
// frame across threads; a crowd under a budget runs at most that many stages a frame, and every
// character still gets its edit (fitted a few frames later, on a slightly longer baseline).
#include <catch2/catch.hpp>

#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include <eemc/bvh/skeleton.hpp>
#include <eemc/emotion_controller.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/offline/sample_motion.hpp>
#include <eemc/synthesis/synthesis_budget.hpp>

#include "support/shipped_models.hpp"

using namespace eemc;

TEST_CASE("synthesis budget: a frame's stages, then none until the next frame", "[synthesis]") {
  SynthesisBudget budget(3);
  CHECK(budget.stagesLeft() == 3);
  CHECK(budget.take());
  CHECK(budget.take());
  CHECK(budget.take());
  CHECK_FALSE(budget.take());
  CHECK(budget.stagesLeft() == 0);
  budget.newFrame();
  CHECK(budget.stagesLeft() == 3);
  budget.setStagesPerFrame(0);  // at least one
  budget.newFrame();
  CHECK(budget.stagesPerFrame() == 1);
  CHECK(budget.take());
  CHECK_FALSE(budget.take());
}

TEST_CASE("synthesis budget: threads taking at once spend exactly the frame's stages", "[synthesis][threads]") {
  SynthesisBudget budget(1000);
  for (int frame = 0; frame < 5; ++frame) {
    budget.newFrame();
    std::atomic<int> taken{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
      threads.emplace_back([&] {
        for (int i = 0; i < 400; ++i) taken += budget.take() ? 1 : 0;
      });
    for (auto& t : threads) t.join();
    CHECK(taken == 1000);
    CHECK(budget.stagesLeft() == 0);
  }
}

TEST_CASE("synthesis budget: a crowd switching at once runs at most the budget a frame, and gets its edits", "[synthesis]") {
  const BvhClip walk = makeSampleWalk();
  const auto models = test::shippedModels();
  constexpr int kCrowd = 8, kStages = 3;
  SynthesisBudget budget(kStages);
  ControllerSettings budgeted;
  budgeted.synthesisBudget = &budget;
  std::vector<EmotionController<Skeleton>> free, capped;
  for (int i = 0; i < kCrowd; ++i) {
    free.push_back(EmotionController<Skeleton>::create(walk.skeleton, models).value());
    capped.push_back(EmotionController<Skeleton>::create(walk.skeleton, models, budgeted).value());
  }
  Pose in(walk.skeleton.jointCount()), out(walk.skeleton.jointCount());
  const Pad sad = findEmotionPreset("Sad")->pad;
  int lastArrival = 0, mostStagesInAFrame = 0;
  for (int f = 0; f < 200; ++f) {
    walk.poseInto(f % walk.frameCount, in);
    budget.newFrame();
    if (f == 60)
      for (int i = 0; i < kCrowd; ++i) {
        REQUIRE(free[static_cast<std::size_t>(i)].setTargetPAD(sad).ok());
        REQUIRE(capped[static_cast<std::size_t>(i)].setTargetPAD(sad).ok());
      }
    for (auto& c : free) REQUIRE(c.update(in, walk.frameTime, out).ok());
    int deferred = 0;
    for (auto& c : capped) {
      const bool waiting = c.synthesisStatus() == SynthesisStatus::kInProgress;
      REQUIRE(c.update(in, walk.frameTime, out).ok());
      deferred += c.lastFrame().synthesisDeferred ? 1 : 0;
      if (waiting && c.synthesisStatus() == SynthesisStatus::kReady) lastArrival = f;
    }
    mostStagesInAFrame = std::max(mostStagesInAFrame, kStages - budget.stagesLeft());
    if (f > 60 && f < 65) CHECK(deferred == kCrowd - kStages);  // the rest wait their turn
  }
  CHECK(mostStagesInAFrame == kStages);
  // Six stages each beside the expression layer (generator, four coefficients, effort): 8 x 6 / 3 = 16
  // frames for the crowd.
  REQUIRE(free.front().synthesisStageCount() == 6);
  ControllerSettings rulesOnly;
  rulesOnly.expression.enabled = false;
  CHECK(EmotionController<Skeleton>::create(walk.skeleton, models, rulesOnly).value().synthesisStageCount() == 9);
  CHECK(lastArrival >= 60 + 15);
  CHECK(lastArrival <= 60 + 18);
  for (int i = 0; i < kCrowd; ++i) {
    INFO(i);
    const auto& a = free[static_cast<std::size_t>(i)];
    const auto& b = capped[static_cast<std::size_t>(i)];
    REQUIRE(b.synthesisStatus() == SynthesisStatus::kReady);
    for (std::size_t k = 0; k < kRuleCoefficientCount; ++k) CHECK(b.coefficients()[k] == Approx(a.coefficients()[k]).margin(0.05));
    CHECK(b.effort() == Approx(a.effort()).margin(0.05));
  }
}
