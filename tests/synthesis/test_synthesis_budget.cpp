// SynthesisBudget: a crowd's cap on synthesis work per frame, in estimated microseconds. A budget hands
// out exactly its microseconds per frame across threads; a stage dearer than the whole budget runs
// alone; a crowd under a budget spends at most the budget a frame, and every character still gets its
// edit (fitted a few frames later, on a slightly longer baseline).
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <limits>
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

TEST_CASE("synthesis budget: a frame's microseconds, then none until the next frame", "[synthesis]") {
  SynthesisBudget budget(30.0);
  CHECK(budget.microsecondsLeft() == 30.0);
  CHECK(budget.take(10.0));
  CHECK(budget.take(10.0));
  CHECK_FALSE(budget.take(10.5));  // 10 left
  CHECK(budget.take(10.0));
  CHECK_FALSE(budget.take(0.5));
  CHECK(budget.microsecondsLeft() == 0.0);
  budget.newFrame();
  CHECK(budget.microsecondsLeft() == 30.0);
  budget.setMicrosecondsPerFrame(12.0);
  CHECK(budget.microsecondsLeft() == 30.0);  // from the next frame
  budget.newFrame();
  CHECK(budget.microsecondsPerFrame() == 12.0);
  CHECK(budget.microsecondsLeft() == 12.0);
}

TEST_CASE("synthesis budget: a stage dearer than the whole budget runs alone, on an untouched frame", "[synthesis]") {
  SynthesisBudget budget(5.0);
  CHECK(budget.take(20.0));  // nothing taken yet: it runs, and spends the frame
  CHECK(budget.microsecondsLeft() == 0.0);
  CHECK_FALSE(budget.take(1.0));
  budget.newFrame();
  CHECK(budget.take(2.0));
  CHECK_FALSE(budget.take(20.0));  // the frame is touched: it waits for the next
  budget.newFrame();
  CHECK(budget.take(20.0));
}

TEST_CASE("synthesis budget: a non-finite or tiny budget is the least one, a bad cost a tiny one", "[synthesis][errors]") {
  for (double bad : {0.0, -5.0, std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::infinity()}) {
    INFO(bad);
    SynthesisBudget budget(bad);
    CHECK(budget.microsecondsPerFrame() == SynthesisBudget::kMinMicrosecondsPerFrame);
    budget.setMicrosecondsPerFrame(bad);
    CHECK(budget.microsecondsPerFrame() == SynthesisBudget::kMinMicrosecondsPerFrame);
  }
  SynthesisBudget budget(10.0);
  CHECK(budget.take(std::numeric_limits<double>::quiet_NaN()));
  CHECK(budget.take(-3.0));
  CHECK(budget.microsecondsLeft() == Approx(10.0).margin(0.01));
  CHECK(SynthesisBudget(std::numeric_limits<double>::infinity()).microsecondsPerFrame() == SynthesisBudget::kMinMicrosecondsPerFrame);
}

TEST_CASE("synthesis budget: threads taking at once spend exactly the frame's microseconds", "[synthesis][threads]") {
  SynthesisBudget budget(1000.0);
  for (int frame = 0; frame < 5; ++frame) {
    budget.newFrame();
    std::atomic<int> taken{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
      threads.emplace_back([&] {
        for (int i = 0; i < 400; ++i) taken += budget.take(1.0) ? 1 : 0;
      });
    for (auto& t : threads) t.join();
    CHECK(taken == 1000);
    CHECK(budget.microsecondsLeft() == 0.0);
  }
}

TEST_CASE("synthesis budget: a crowd switching at once spends at most the budget a frame, and gets its edits", "[synthesis]") {
  const BvhClip walk = makeSampleWalk();
  const auto models = test::shippedModels();
  constexpr int kCrowd = 8;
  constexpr double kBudget = 60.0;  // about two stages
  SynthesisBudget budget(kBudget);
  ControllerSettings budgeted;
  budgeted.synthesisBudget = &budget;
  std::vector<EmotionController<Skeleton>> free, capped;
  for (int i = 0; i < kCrowd; ++i) {
    free.push_back(EmotionController<Skeleton>::create(walk.skeleton, models).value());
    capped.push_back(EmotionController<Skeleton>::create(walk.skeleton, models, budgeted).value());
  }
  Pose in(walk.skeleton.jointCount()), out(walk.skeleton.jointCount());
  const Pad sad = findEmotionPreset("Sad")->pad;
  int lastArrival = 0, framesDeferring = 0;
  double mostSpent = 0.0, totalCost = 0.0;
  for (int f = 0; f < 300; ++f) {
    walk.poseInto(f % walk.frameCount, in);
    budget.newFrame();
    if (f == 60)
      for (int i = 0; i < kCrowd; ++i) {
        REQUIRE(free[static_cast<std::size_t>(i)].setTargetPAD(sad).ok());
        REQUIRE(capped[static_cast<std::size_t>(i)].setTargetPAD(sad).ok());
      }
    for (auto& c : free) REQUIRE(c.update(in, walk.frameTime, out).ok());
    double spent = 0.0;
    int deferred = 0;
    for (auto& c : capped) {
      const bool waiting = c.synthesisStatus() == SynthesisStatus::kInProgress;
      const double cost = c.nextSynthesisStageCost();
      REQUIRE(cost > 0.0);
      REQUIRE(c.update(in, walk.frameTime, out).ok());
      if (c.lastFrame().synthesisDeferred) {
        ++deferred;
        CHECK(budget.microsecondsLeft() < cost);  // it waits only for want of budget
      } else if (waiting) {
        spent += cost;
      }
      if (waiting && c.synthesisStatus() == SynthesisStatus::kReady) lastArrival = f;
    }
    mostSpent = std::max(mostSpent, spent);
    totalCost += spent;
    framesDeferring += deferred > 0 ? 1 : 0;
    if (f > 60 && f < 65) CHECK(deferred > 0);  // the crowd's first stages alone cost more than the budget
  }
  CHECK(mostSpent <= kBudget);
  CHECK(mostSpent >= kBudget / 2);
  // Six stages each beside the expression layer (generator, four coefficients, effort); at most the
  // budget a frame, so the crowd needs at least its whole cost over the budget in frames.
  REQUIRE(free.front().synthesisStageCount() == 6);
  ControllerSettings rulesOnly;
  rulesOnly.expression.enabled = false;
  CHECK(EmotionController<Skeleton>::create(walk.skeleton, models, rulesOnly).value().synthesisStageCount() == 9);
  CHECK(lastArrival - 60 >= static_cast<int>(std::floor(totalCost / kBudget)) - 1);
  CHECK(lastArrival - 60 <= static_cast<int>(std::ceil(totalCost / (kBudget / 2))) + 1);
  CHECK(framesDeferring >= 5);
  for (int i = 0; i < kCrowd; ++i) {
    INFO(i);
    const auto& a = free[static_cast<std::size_t>(i)];
    const auto& b = capped[static_cast<std::size_t>(i)];
    REQUIRE(b.synthesisStatus() == SynthesisStatus::kReady);
    for (std::size_t k = 0; k < kRuleCoefficientCount; ++k) CHECK(b.coefficients()[k] == Approx(a.coefficients()[k]).margin(0.05));
    CHECK(b.effort() == Approx(a.effort()).margin(0.05));
  }
}

TEST_CASE("synthesis budget: a stage's estimated cost follows its kind and the baseline it fits", "[synthesis]") {
  const BvhClip walk = makeSampleWalk();
  auto ctl = EmotionController<Skeleton>::create(walk.skeleton, test::shippedModels()).value();
  Pose in(walk.skeleton.jointCount()), out(walk.skeleton.jointCount());
  for (int f = 0; f < 400; ++f) {
    walk.poseInto(f % walk.frameCount, in);
    REQUIRE(ctl.update(in, walk.frameTime, out).ok());
  }
  const double keyframes = ctl.baselineKeyframes();
  REQUIRE(keyframes == ctl.settings().synthesis.baselineCapacity);
  REQUIRE(ctl.setTargetPAD(findEmotionPreset("Sad")->pad).ok());
  std::vector<double> costs;
  while (ctl.synthesisStatus() == SynthesisStatus::kInProgress) {
    costs.push_back(ctl.nextSynthesisStageCost());
    walk.poseInto(0, in);
    REQUIRE(ctl.update(in, walk.frameTime, out).ok());
  }
  REQUIRE(costs.size() == 6);
  CHECK(costs[0] == SynthesisStageCost::kDirectGenerator);
  for (std::size_t k = 1; k < 5; ++k) CHECK(costs[k] == Approx(SynthesisStageCost::kFitBase + SynthesisStageCost::kFitPerKeyframe * keyframes));
  CHECK(costs[5] == Approx(SynthesisStageCost::kEffortBase + SynthesisStageCost::kEffortPerKeyframe * keyframes));
}
