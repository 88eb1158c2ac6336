// updateCrowd(): a batch of characters per call, as a job system runs them. Batches on two threads
// compute what one thread computes, bit for bit; a shared budget is spent exactly; bad members fail
// alone; a frame allocates nothing.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <span>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/crowd_update.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/offline/sample_motion.hpp>
#include <eemc/synthesis/synthesis_budget.hpp>

#include "support/no_allocation_scope.hpp"
#include "support/shipped_models.hpp"

using namespace eemc;

namespace {

using Controller = EmotionController<Skeleton>;
using Member = CrowdMember<Skeleton>;

// A crowd of siblings on the sample walk, each `7 i` frames into the loop, split into `batches` equal
// batches; batch b's characters use budgets[b] (may be null). Every frame is recorded for comparison.
class Crowd {
 public:
  Crowd(const BvhClip& walk, int size, int batches, std::span<SynthesisBudget* const> budgets) : walk_(walk), poses_(walk.poses()) {
    const auto n = static_cast<std::size_t>(size);
    controllers_.reserve(n);
    in_.assign(n, Pose(walk.skeleton.jointCount()));
    out_.assign(n, Pose(walk.skeleton.jointCount()));
    members_.resize(n);
    perBatch_ = (size + batches - 1) / batches;
    std::vector<Controller> prototypes;
    for (int b = 0; b < batches; ++b) {
      ControllerSettings settings;
      settings.synthesisBudget = budgets[static_cast<std::size_t>(b)];
      prototypes.push_back(Controller::create(walk.skeleton, test::shippedModels(), settings).value());
    }
    for (std::size_t i = 0; i < n; ++i) {
      controllers_.push_back(prototypes[i / static_cast<std::size_t>(perBatch_)].sibling());
      members_[i] = {&controllers_[i], in_[i].translations, in_[i].rotations, out_[i].translations, out_[i].rotations, {}};
    }
  }
  Crowd(const Crowd&) = delete;
  Crowd& operator=(const Crowd&) = delete;

  std::span<Member> batch(int b) {
    const auto first = static_cast<std::size_t>(b * perBatch_);
    return std::span<Member>(members_).subspan(first, std::min(static_cast<std::size_t>(perBatch_), members_.size() - first));
  }
  int batches() const { return static_cast<int>((members_.size() + static_cast<std::size_t>(perBatch_) - 1) / static_cast<std::size_t>(perBatch_)); }

  // The engine's part of frame f, before the batches run: each character's baseline, and requests.
  void prepare(int f) {
    static const Pad targets[4] = {findEmotionPreset("Sad")->pad, findEmotionPreset("Happy")->pad, findEmotionPreset("Angry")->pad,
                                   findEmotionPreset("Tired")->pad};
    for (std::size_t i = 0; i < members_.size(); ++i) {
      const Pose& p = poses_[(static_cast<std::size_t>(f) + 7 * i) % poses_.size()];
      std::copy(p.translations.begin(), p.translations.end(), in_[i].translations.begin());
      std::copy(p.rotations.begin(), p.rotations.end(), in_[i].rotations.begin());
      if (f == 20) REQUIRE(controllers_[i].setTargetPAD(targets[i % 4]).ok());
      if (f == 80) REQUIRE(controllers_[i].setTargetPAD(targets[(i + 1) % 4]).ok());
    }
  }
  // After the batches: every character's edited pose, appended.
  void record() {
    for (const Pose& p : out_) {
      translations.insert(translations.end(), p.translations.begin(), p.translations.end());
      rotations.insert(rotations.end(), p.rotations.begin(), p.rotations.end());
    }
  }
  double frameTime() const { return walk_.frameTime; }
  const std::vector<Controller>& controllers() const { return controllers_; }
  std::span<Member> members() { return members_; }
  Pose& input(std::size_t i) { return in_[i]; }

  std::vector<Vec3> translations;
  std::vector<Quat> rotations;

 private:
  const BvhClip& walk_;
  std::vector<Pose> poses_;
  std::vector<Controller> controllers_;
  std::vector<Pose> in_, out_;
  std::vector<Member> members_;
  int perBatch_ = 1;
};

// One frame's batches, each on a thread of its own (threaded) or one after another on this thread.
// No Catch2 assertion runs inside a thread (Catch2 is not thread-safe): the reports come back.
std::vector<CrowdBatchReport> runFrame(Crowd& crowd, bool threaded) {
  std::vector<CrowdBatchReport> reports(static_cast<std::size_t>(crowd.batches()));
  if (!threaded) {
    for (int b = 0; b < crowd.batches(); ++b) reports[static_cast<std::size_t>(b)] = updateCrowd(crowd.batch(b), crowd.frameTime());
    return reports;
  }
  std::vector<std::thread> workers;
  for (int b = 0; b < crowd.batches(); ++b)
    workers.emplace_back([&crowd, &reports, b] { reports[static_cast<std::size_t>(b)] = updateCrowd(crowd.batch(b), crowd.frameTime()); });
  for (std::thread& w : workers) w.join();
  return reports;
}

constexpr int kCrowdSize = 24;
constexpr int kFrames = 150;

}  // namespace

TEST_CASE("updateCrowd: two threads on disjoint batches, a shared budget and bundle, compute the single-threaded crowd bit for bit",
          "[crowd][threads]") {
  const BvhClip walk = makeSampleWalk();
  // The budget is shared by both threads' characters. It has room for a stage of every character, so
  // that who takes it first cannot change what anyone computes (the next test makes one bind).
  constexpr double kRoom = kCrowdSize * 100.0;
  SynthesisBudget shared(kRoom);
  SynthesisBudget* const oneBudget[] = {&shared};
  SynthesisBudget* const bothShare[] = {&shared, &shared};
  Crowd single(walk, kCrowdSize, 1, oneBudget), threaded(walk, kCrowdSize, 2, bothShare);
  double workTaken = 0.0;
  int edited = 0;
  for (int f = 0; f < kFrames; ++f) {
    for (Crowd* c : {&single, &threaded}) c->prepare(f);
    shared.newFrame();
    const CrowdBatchReport one = runFrame(single, false)[0];
    shared.newFrame();
    const std::vector<CrowdBatchReport> two = runFrame(threaded, true);
    workTaken += kRoom - shared.microsecondsLeft();
    REQUIRE(one.updated == kCrowdSize);
    REQUIRE(two[0].updated + two[1].updated == kCrowdSize);
    CHECK(one.synthesisDeferred + two[0].synthesisDeferred + two[1].synthesisDeferred == 0);
    CHECK(two[0].edited + two[1].edited == one.edited);
    edited += one.edited;
    single.record();
    threaded.record();
  }
  // Two switches, each a full synthesis, taken from both threads: at least the cheapest stage's cost per stage.
  CHECK(workTaken >= 2 * kCrowdSize * threaded.controllers().front().synthesisStageCount() * SynthesisStageCost::kFitBase);
  CHECK(edited > kCrowdSize * 100);
  for (const Controller& c : threaded.controllers()) CHECK(c.synthesisStatus() == SynthesisStatus::kReady);
  REQUIRE(single.translations.size() == threaded.translations.size());
  CHECK(single.translations == threaded.translations);
  CHECK(single.rotations == threaded.rotations);
  for (std::size_t i = 0; i < single.controllers().size(); ++i) {
    CHECK(single.controllers()[i].coefficients() == threaded.controllers()[i].coefficients());
    CHECK(single.controllers()[i].clipFinal() == threaded.controllers()[i].clipFinal());
  }
}

TEST_CASE("updateCrowd: a binding budget shared by two threads is spent exactly each frame and every edit arrives", "[crowd][threads]") {
  const BvhClip walk = makeSampleWalk();
  constexpr double kBudget = 100.0;  // a few stages
  SynthesisBudget shared(kBudget);
  SynthesisBudget* const bothShare[] = {&shared, &shared};
  Crowd crowd(walk, kCrowdSize, 2, bothShare);
  const double capacity = crowd.controllers().front().settings().synthesis.baselineCapacity;
  const double dearestStage =
      std::max({SynthesisStageCost::kDirectGenerator, SynthesisStageCost::kFitBase + SynthesisStageCost::kFitPerKeyframe * capacity,
                SynthesisStageCost::kEffortBase + SynthesisStageCost::kEffortPerKeyframe * capacity});
  int framesDeferring = 0;
  for (int f = 0; f < kFrames; ++f) {
    crowd.prepare(f);
    shared.newFrame();
    const std::vector<CrowdBatchReport> two = runFrame(crowd, true);
    const int deferred = two[0].synthesisDeferred + two[1].synthesisDeferred;
    if (deferred > 0) {
      ++framesDeferring;
      // Someone waited, so what is left would not pay for the dearest stage.
      CHECK(shared.microsecondsLeft() < dearestStage);
    }
  }
  CHECK(framesDeferring > 10);
  for (const Controller& c : crowd.controllers()) CHECK(c.synthesisStatus() == SynthesisStatus::kReady);
}

TEST_CASE("updateCrowd: with a budget per batch, binding, two threads compute the same batches run on one thread", "[crowd][threads]") {
  const BvhClip walk = makeSampleWalk();
  SynthesisBudget a1(60.0), b1(60.0), a2(60.0), b2(60.0);
  SynthesisBudget* const oneThread[] = {&a1, &b1};
  SynthesisBudget* const twoThreads[] = {&a2, &b2};
  Crowd sequential(walk, kCrowdSize, 2, oneThread), threaded(walk, kCrowdSize, 2, twoThreads);
  int deferred = 0;
  for (int f = 0; f < kFrames; ++f) {
    for (Crowd* c : {&sequential, &threaded}) c->prepare(f);
    for (SynthesisBudget* b : {&a1, &b1, &a2, &b2}) b->newFrame();
    const std::vector<CrowdBatchReport> one = runFrame(sequential, false);
    const std::vector<CrowdBatchReport> two = runFrame(threaded, true);
    for (std::size_t b = 0; b < 2; ++b) {
      CHECK(one[b].synthesisDeferred == two[b].synthesisDeferred);
      deferred += one[b].synthesisDeferred;
    }
    sequential.record();
    threaded.record();
  }
  CHECK(deferred > 100);  // the budgets bound
  CHECK(sequential.translations == threaded.translations);
  CHECK(sequential.rotations == threaded.rotations);
}

TEST_CASE("updateCrowd: a bad member fails alone with its error; a frame allocates nothing", "[crowd][alloc][errors]") {
  const BvhClip walk = makeSampleWalk();
  SynthesisBudget* const none[] = {nullptr};
  Crowd crowd(walk, 6, 1, none);
  for (int f = 0; f < 30; ++f) {
    crowd.prepare(f);
    REQUIRE(updateCrowd(crowd.members(), crowd.frameTime()).updated == 6);
  }
  // Member 2 gets a NaN rotation, member 4 loses its controller.
  crowd.prepare(30);
  std::span<Member> members = crowd.members();
  const std::vector<Quat> lastGood(members[2].outRotations.begin(), members[2].outRotations.end());
  crowd.input(2).rotations[5].x = std::numeric_limits<double>::quiet_NaN();
  Controller* fourth = members[4].controller;
  members[4].controller = nullptr;
  const CrowdBatchReport report = updateCrowd(members, crowd.frameTime());
  CHECK(report.updated == 4);
  CHECK(report.failed == 2);
  REQUIRE_FALSE(members[2].status.ok());
  CHECK_THAT(members[2].status.error().message, Catch::Contains("joint 5 rotation is not finite"));
  CHECK(std::equal(lastGood.begin(), lastGood.end(), members[2].outRotations.begin()));  // the last good pose, kept
  REQUIRE_FALSE(members[4].status.ok());
  CHECK_THAT(members[4].status.error().message, Catch::Contains("updateCrowd: a member has no controller"));
  for (int i : {0, 1, 3, 5}) CHECK(members[static_cast<std::size_t>(i)].status.ok());
  members[4].controller = fourth;

  // A frame that follows a failure, and a switch, allocate nothing.
  eemc_test::NoAllocationScope scope;
  int updated = 0;
  for (int f = 31; f < 100; ++f) {
    crowd.prepare(f);
    updated += updateCrowd(members, crowd.frameTime()).updated;
  }
  CHECK(scope.allocations() == 0);
  CHECK(updated == 6 * 69);
  for (const Member& m : members) CHECK(m.status.ok());
}
