#include <cmath>
#include <limits>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/emotion_controller.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/no_allocation_scope.hpp"
#include "support/shared_data.hpp"
#include "support/shipped_models.hpp"
#include "support/world_difference.hpp"

using namespace eemc;

namespace {

using test::maxWorldDifference;
using test::shippedModels;

struct Run {
  BvhClip clip = makeSampleWalk();
  EmotionController<Skeleton> ctl;
  Pose in, out;
  explicit Run(ControllerSettings settings = {})
      : ctl(EmotionController<Skeleton>::create(clip.skeleton, shippedModels(), settings).value()),
        in(clip.skeleton.jointCount()),
        out(clip.skeleton.jointCount()) {}
  Status frame(int f) {
    clip.poseInto(f % clip.frameCount, in);
    return ctl.update(in, clip.frameTime, out);
  }
};

}  // namespace

TEST_CASE("Controller: creation validates its inputs", "[controller][errors]") {
  const BvhClip clip = makeSampleWalk();
  CHECK_THAT(EmotionController<Skeleton>::create(clip.skeleton, nullptr).error().message, Catch::Contains("no model bundle"));
  ControllerSettings bad;
  bad.intensity = 1.5;
  CHECK_THAT(EmotionController<Skeleton>::create(clip.skeleton, shippedModels(), bad).error().message, Catch::Contains("intensity"));
  JointDesc lone;
  lone.name = "Hips";
  auto noRoles = Skeleton::create({lone});
  REQUIRE(noRoles.ok());
  CHECK_THAT(EmotionController<Skeleton>::create(*noRoles, shippedModels()).error().message, Catch::Contains("roles not found"));
}

static ControllerSettings readingBaseline() {
  ControllerSettings s;
  s.classifyBaseline = true;
  return s;
}

TEST_CASE("Controller: without a target the shown pose is the baseline", "[controller]") {
  Run r(readingBaseline());
  for (int f = 0; f < 120; ++f) {
    REQUIRE(r.frame(f).ok());
    CHECK(maxWorldDifference(r.clip.skeleton, r.in, r.out) == 0.0);
  }
  CHECK(r.ctl.synthesisStatus() == SynthesisStatus::kIdle);
  const Classification shown = r.ctl.classify(), base = r.ctl.baselineClassification();
  CHECK(shown.status == ClassificationStatus::kFinished);
  CHECK(shown.live == base.live);
  CHECK(r.ctl.clipFinal() == r.ctl.baselineClipFinal());
}

TEST_CASE("Controller: the baseline is read only when asked; its features feed the fit either way", "[controller]") {
  Run quiet, reading(readingBaseline());
  for (int f = 0; f < 120; ++f) REQUIRE((quiet.frame(f).ok() && reading.frame(f).ok()));
  CHECK(quiet.ctl.baselineClassification().status == ClassificationStatus::kStopped);
  CHECK(quiet.ctl.baselineClassification().keyframes == 0);
  CHECK(reading.ctl.baselineClassification().keyframes == quiet.ctl.classify().keyframes);
  CHECK(quiet.ctl.classify().live == reading.ctl.classify().live);
  CHECK(quiet.ctl.baselineKeyframes() == reading.ctl.baselineKeyframes());
  REQUIRE(quiet.ctl.setTargetPAD(-0.6f, -0.4f, -0.3f).ok());
  REQUIRE(reading.ctl.setTargetPAD(-0.6f, -0.4f, -0.3f).ok());
  REQUIRE(quiet.ctl.finishSynthesis().ok());
  REQUIRE(reading.ctl.finishSynthesis().ok());
  CHECK(quiet.ctl.coefficients() == reading.ctl.coefficients());
}

TEST_CASE("Controller: a target is synthesised without blocking, then blended in without a pop", "[controller]") {
  Run r;
  for (int f = 0; f < 40; ++f) REQUIRE(r.frame(f).ok());  // 1.3 s of baseline
  REQUIRE(r.ctl.setTargetPAD(-0.6f, -0.4f, -0.3f).ok());
  CHECK(r.ctl.synthesisStatus() == SynthesisStatus::kInProgress);
  int framesToReady = 0;
  Pose previous = r.out;
  double largestStep = 0.0, largestBaselineStep = 0.0;
  Pose previousIn = r.in;
  for (int f = 40; f < 140; ++f) {
    REQUIRE(r.frame(f).ok());
    if (r.ctl.synthesisStatus() == SynthesisStatus::kInProgress) {
      ++framesToReady;
      CHECK(maxWorldDifference(r.clip.skeleton, r.in, r.out) == 0.0);  // the previous edit (none) stays until ready
    }
    largestStep = std::max(largestStep, maxWorldDifference(r.clip.skeleton, previous, r.out));
    largestBaselineStep = std::max(largestBaselineStep, maxWorldDifference(r.clip.skeleton, previousIn, r.in));
    previous = r.out;
    previousIn = r.in;
  }
  CHECK(r.ctl.synthesisStatus() == SynthesisStatus::kReady);
  CHECK(framesToReady == r.ctl.synthesisStageCount() - 1);  // one stage per frame, the last one's frame not counted
  CHECK(r.ctl.lastFrame().blend == 1.0);
  CHECK(r.ctl.lastFrame().edited);
  CHECK(r.ctl.lastFrame().ik.hingeViolations == 0);
  // The edit shows...
  CHECK(maxWorldDifference(r.clip.skeleton, r.in, r.out) > 0.01);
  // ...and arrived smoothly: no frame moved a joint much further than the baseline itself does.
  INFO("largest frame-to-frame joint move " << largestStep << " m, baseline " << largestBaselineStep << " m");
  CHECK(largestStep < 1.5 * largestBaselineStep);
  bool moved = false;
  for (double c : r.ctl.coefficients()) moved = moved || std::abs(c - 1.0) > 1e-3;
  CHECK(moved);

  // Back to the baseline, also blended.
  r.ctl.clearTarget();
  for (int f = 140; f < 170; ++f) REQUIRE(r.frame(f).ok());
  CHECK(maxWorldDifference(r.clip.skeleton, r.in, r.out) < 1e-9);
}

TEST_CASE("Controller: intensity scales the edit, and zero shows the baseline", "[controller]") {
  auto editSize = [](double intensity) {
    ControllerSettings s;
    s.intensity = intensity;
    s.transitionSeconds = 0.0;
    Run r(s);
    for (int f = 0; f < 40; ++f) REQUIRE(r.frame(f).ok());
    REQUIRE(r.ctl.setTargetPAD(-0.5f, 0.8f, 0.9f).ok());
    double size = 0.0;
    for (int f = 40; f < 100; ++f) {
      REQUIRE(r.frame(f).ok());
      size = std::max(size, maxWorldDifference(r.clip.skeleton, r.in, r.out));
    }
    return size;
  };
  const double none = editSize(0.0), half = editSize(0.5), full = editSize(1.0);
  CHECK(none == 0.0);
  CHECK(half > 0.0);
  CHECK(half < full);
}

// The controller keeps a pointer to its skeleton, so binding a temporary must not compile.
template <class S>
constexpr bool kCreateTakesTemporary = requires(std::shared_ptr<const ModelBundle> m) {
  EmotionController<S>::create(std::declval<S>(), m);
};
template <class S>
constexpr bool kCreateTakesLvalue = requires(const S& s, std::shared_ptr<const ModelBundle> m) {
  EmotionController<S>::create(s, m);
};
static_assert(!kCreateTakesTemporary<Skeleton>);
static_assert(kCreateTakesLvalue<Skeleton>);

TEST_CASE("Controller: bad input is rejected and the last good pose is kept", "[controller][errors]") {
  Run r;
  for (int f = 0; f < 10; ++f) REQUIRE(r.frame(f).ok());
  const Pose good = r.out;
  CHECK_THAT(r.ctl.setTargetPAD(1.5f, 0.0f, 0.0f).error().message, Catch::Contains("[-1, 1]"));
  CHECK_THAT(r.ctl.setTargetPAD(std::nanf(""), 0.0f, 0.0f).error().message, Catch::Contains("finite"));
  CHECK(r.ctl.target() == std::nullopt);
  Pose nan = r.in;
  nan.rotations[4].x = std::nan("");
  Pose out = r.out;
  CHECK_THAT(r.ctl.update(nan, r.clip.frameTime, out).error().message, Catch::Contains("joint 4 rotation is not finite"));
  CHECK(maxWorldDifference(r.clip.skeleton, out, good) == 0.0);
  for (const double dt : {-0.1, 1e-300, 1e-6, std::numeric_limits<double>::infinity(), std::nan(""), 1e9})
    CHECK_THAT(r.ctl.update(r.in, dt, out).error().message, Catch::Contains("dt must be 0 (a pause) or between 1e-5 s and an hour"));
  Pose small(3);
  CHECK_THAT(r.ctl.update(small, r.clip.frameTime, out).error().message, Catch::Contains("skeleton has 21 joints"));
  // Finite but absurd: a zero or a 1e6-norm quaternion, a translation of 1e308.
  for (const Quat q : {Quat(0, 0, 0, 0), Quat(1e6, 0, 0, 0), Quat(1.01, 0, 0, 0)}) {
    Pose bad = r.in;
    bad.rotations[4] = q;
    CHECK_THAT(r.ctl.update(bad, r.clip.frameTime, out).error().message, Catch::Contains("joint 4 rotation is not a unit quaternion"));
  }
  Pose far = r.in;
  far.translations[0].x = 1e308;
  CHECK_THAT(r.ctl.update(far, r.clip.frameTime, out).error().message, Catch::Contains("joint 0 translation is beyond 1e7"));
  CHECK(maxWorldDifference(r.clip.skeleton, out, good) == 0.0);
  Pose drift = r.in;  // float round-off stays within the tolerance
  drift.rotations[4] *= 1.0f + 1e-5f;
  CHECK(r.ctl.update(drift, r.clip.frameTime, out).ok());
  CHECK(r.ctl.setIntensity(-0.1).ok() == false);
  // Still running normally afterwards.
  REQUIRE(r.frame(10).ok());
}

TEST_CASE("Controller: a pause holds the pose; a hitch counts as one sixth of a second", "[controller]") {
  Run r;
  REQUIRE(r.ctl.setTargetPAD(-0.6f, -0.4f, -0.3f).ok());
  for (int f = 0; f < 60; ++f) REQUIRE(r.frame(f).ok());
  const Pose shown = r.out;
  const int baseline = r.ctl.baselineKeyframes();
  // Paused for many frames, with the game still passing poses: nothing moves, nothing advances.
  for (int f = 60; f < 90; ++f) {
    r.clip.poseInto(f, r.in);
    Pose out = r.out;
    REQUIRE(r.ctl.update(r.in, 0.0, out).ok());
    CHECK(r.ctl.lastFrame().held);
    CHECK(maxWorldDifference(r.clip.skeleton, out, shown) == 0.0);
  }
  CHECK(r.ctl.baselineKeyframes() == baseline);
  // Resumed: the next frame continues from where the pause began, without a jump.
  REQUIRE(r.frame(60).ok());
  CHECK_FALSE(r.ctl.lastFrame().held);
  CHECK(maxWorldDifference(r.clip.skeleton, r.out, shown) < 0.15);  // one frame of walking, no reset
  // A half-second hitch is accepted and advances the controller by 1/6 s.
  r.clip.poseInto(75, r.in);
  REQUIRE(r.ctl.update(r.in, 0.5, r.out).ok());
  CHECK(r.ctl.lastFrame().timeStep == EmotionController<Skeleton>::kMaxFrameStep);
  for (int f = 76; f < 120; ++f) REQUIRE(r.frame(f).ok());
  CHECK(r.ctl.baselineKeyframes() > baseline);
}

TEST_CASE("Controller: zero heap allocations per frame after warm-up, synthesis included", "[controller][alloc]") {
  Run r;
  for (int f = 0; f < 60; ++f) REQUIRE(r.frame(f).ok());
  REQUIRE(r.ctl.setTargetPAD(0.8f, 0.5f, 0.15f).ok());
  eemc_test::NoAllocationScope scope;
  for (int f = 60; f < 200; ++f) {
    REQUIRE(r.frame(f).ok());
    if (f == 120) REQUIRE(r.ctl.setTargetPAD(-0.6f, 0.7f, -0.8f).ok());
    if (f == 150) REQUIRE(r.ctl.classify().keyframes > 0);
  }
  CHECK(r.ctl.synthesisStatus() == SynthesisStatus::kReady);
  CHECK(scope.allocations() == 0);
}

TEST_CASE("Controller: a sibling shares the IK tables but starts without history", "[controller]") {
  Run prototype, separate;
  for (int f = 0; f < 60; ++f) {
    if (f == 30) REQUIRE(prototype.ctl.setTargetPAD(-0.6f, -0.4f, -0.3f).ok());
    REQUIRE(prototype.frame(f).ok());
  }
  EmotionController<Skeleton> sibling = prototype.ctl.sibling();
  CHECK(&sibling.ikSolver() == &prototype.ctl.ikSolver());
  CHECK(&separate.ctl.ikSolver() != &prototype.ctl.ikSolver());
  const EmotionController<Skeleton> copy = prototype.ctl;
  CHECK(&copy.ikSolver() == &prototype.ctl.ikSolver());
  CHECK(sibling.baselineKeyframes() == 0);
  CHECK(!sibling.target());
  CHECK(sibling.synthesisStatus() == SynthesisStatus::kIdle);
  CHECK(sibling.classify().status == ClassificationStatus::kStopped);

  // Fed alike, a sibling and a controller of its own compute the same poses, edit included.
  Pose in(separate.clip.skeleton.jointCount()), out(separate.clip.skeleton.jointCount());
  double largestEdit = 0.0;
  for (int f = 0; f < 120; ++f) {
    if (f == 40) {
      REQUIRE(sibling.setTargetPAD(0.3f, 0.3f, 0.9f).ok());
      REQUIRE(separate.ctl.setTargetPAD(0.3f, 0.3f, 0.9f).ok());
    }
    separate.clip.poseInto(f, in);
    REQUIRE(sibling.update(in, separate.clip.frameTime, out).ok());
    REQUIRE(separate.frame(f).ok());
    REQUIRE(out.rotations == separate.out.rotations);
    REQUIRE(out.translations == separate.out.translations);
    largestEdit = std::max(largestEdit, maxWorldDifference(separate.clip.skeleton, in, out));
  }
  CHECK(largestEdit > 0.01);
  CHECK(sibling.clipFinal() == separate.ctl.clipFinal());
}

TEST_CASE("Controller: a per-character IK iteration limit equals a controller built with that cap", "[controller][alloc]") {
  ControllerSettings cappedSettings;
  cappedSettings.ik.spine.maxIterations = 1;
  Run full, limited, built(cappedSettings);
  const int cap = full.ctl.settings().ik.spine.maxIterations;
  CHECK(full.ctl.ikIterationLimit() == cap);
  CHECK(built.ctl.ikIterationLimit() == 1);
  // Out of range: refused with the range, and the limit unchanged.
  for (const int bad : {0, -3, cap + 1}) {
    const Status st = limited.ctl.setIkIterationLimit(bad);
    REQUIRE_FALSE(st.ok());
    CHECK(st.error().code == ErrorCode::kInvalidArgument);
    CHECK_THAT(st.error().message, Catch::Contains("setIkIterationLimit: must be in [1, " + std::to_string(cap) + "]"));
    CHECK_THAT(st.error().message, Catch::Contains("ik.spine.maxIterations"));
  }
  CHECK(limited.ctl.ikIterationLimit() == cap);
  CHECK_FALSE(built.ctl.setIkIterationLimit(2).ok());  // never above the controller's own cap
  {
    eemc_test::NoAllocationScope scope;
    REQUIRE(limited.ctl.setIkIterationLimit(1).ok());
    CHECK(scope.allocations() == 0);
  }
  CHECK(limited.ctl.ikIterationLimit() == 1);
  const EmotionController<Skeleton> sibling = limited.ctl.sibling();
  CHECK(sibling.ikIterationLimit() == cap);
  int binds = 0;
  for (int f = 0; f < 150; ++f) {
    if (f == 30)
      for (Run* r : {&full, &limited, &built}) REQUIRE(r->ctl.setTargetPAD(-0.6f, -0.4f, -0.3f).ok());
    if (f == 100)  // the limit outlives a new stream
      for (Run* r : {&full, &limited, &built}) r->ctl.resetStream();
    for (Run* r : {&full, &limited, &built}) REQUIRE(r->frame(f).ok());
    REQUIRE(limited.out.rotations == built.out.rotations);
    REQUIRE(limited.out.translations == built.out.translations);
    CHECK(limited.ctl.lastFrame().ik.spineIterations <= 1);
    binds += full.ctl.lastFrame().ik.spineIterations > 1 && full.out.rotations != limited.out.rotations;
  }
  CHECK(binds > 0);
  const EmotionController<Skeleton> copy = limited.ctl;
  CHECK(copy.ikIterationLimit() == 1);
}

TEST_CASE("Controller: setTargetPAD every frame still brings the edit (same target: no restart; new ones: queued)", "[controller]") {
  SECTION("the same target every frame") {
    Run r;
    int edited = 0;
    for (int f = 0; f < 200; ++f) {
      if (f >= 30) REQUIRE(r.ctl.setTargetPAD(-0.6f, -0.4f, -0.3f).ok());
      REQUIRE(r.frame(f).ok());
      edited += r.ctl.lastFrame().edited;
    }
    CHECK(r.ctl.synthesisStatus() == SynthesisStatus::kReady);
    CHECK(r.ctl.coefficients() != kNeutralCoefficients);
    CHECK(edited > 100);
  }
  SECTION("two targets alternating every frame: each arrives in turn") {
    Run r;
    const Pad sad{-0.6f, -0.4f, -0.3f}, happy{0.8f, 0.5f, 0.15f};
    int edited = 0, changes = 0;
    RuleCoefficients last = kNeutralCoefficients;
    for (int f = 0; f < 300; ++f) {
      if (f >= 30) REQUIRE(r.ctl.setTargetPAD(f % 2 ? sad : happy).ok());
      REQUIRE(r.frame(f).ok());
      edited += r.ctl.lastFrame().edited;
      changes += r.ctl.coefficients() != last;
      last = r.ctl.coefficients();
    }
    CHECK(edited > 200);
    CHECK(changes >= 10);  // one finished synthesis after another
  }
  SECTION("asking again for the edit on screen changes nothing") {
    Run r;
    for (int f = 0; f < 80; ++f) {
      if (f == 30) REQUIRE(r.ctl.setTargetPAD(0.3f, 0.3f, 0.9f).ok());
      REQUIRE(r.frame(f).ok());
    }
    REQUIRE(r.ctl.synthesisStatus() == SynthesisStatus::kReady);
    REQUIRE(r.ctl.setTargetPAD(0.3f, 0.3f, 0.9f).ok());
    CHECK(r.ctl.synthesisStatus() == SynthesisStatus::kReady);
    // After clearTarget the same target is synthesised again.
    r.ctl.clearTarget();
    REQUIRE(r.ctl.setTargetPAD(0.3f, 0.3f, 0.9f).ok());
    CHECK(r.ctl.synthesisStatus() == SynthesisStatus::kInProgress);
  }
}

TEST_CASE("Controller: a moved-from controller reports an error from every call, never crashes", "[controller][errors]") {
  Run a;
  for (int f = 0; f < 60; ++f) REQUIRE(a.frame(f).ok());
  REQUIRE(a.ctl.classify().status != ClassificationStatus::kStopped);
  EmotionController<Skeleton> b = std::move(a.ctl);
  REQUIRE_FALSE(b.movedFrom());
  REQUIRE(a.ctl.movedFrom());
  auto movedFromError = [](const Status& st, const char* call) {
    REQUIRE_FALSE(st.ok());
    CHECK(st.error().code == ErrorCode::kInvalidArgument);
    CHECK_THAT(st.error().message, Catch::Contains(std::string("EmotionController::") + call) && Catch::Contains("moved from"));
  };
  a.clip.poseInto(0, a.in);
  movedFromError(a.ctl.update(a.in, a.clip.frameTime, a.out), "update");
  movedFromError(a.ctl.update(a.in.translations, a.in.rotations, a.clip.frameTime, a.out.translations, a.out.rotations), "update");
  movedFromError(a.ctl.setTargetPAD(-0.6f, -0.4f, -0.3f), "setTargetPAD");
  movedFromError(a.ctl.setIntensity(0.5), "setIntensity");
  movedFromError(a.ctl.setTransitionTime(1.0), "setTransitionTime");
  movedFromError(a.ctl.setIkIterationLimit(3), "setIkIterationLimit");
  movedFromError(a.ctl.finishSynthesis(), "finishSynthesis");
  // The rest do nothing or read neutral values.
  a.ctl.clearTarget();
  a.ctl.completeTransition();
  a.ctl.resetStream();
  a.ctl.setCalibration(NeutralCalibration{Pad{0.1f, 0.0f, 0.0f}});
  CHECK_FALSE(a.ctl.expressionActive());
  CHECK_FALSE(a.ctl.target());
  CHECK(a.ctl.classify().status == ClassificationStatus::kStopped);
  CHECK(a.ctl.baselineClassification().status == ClassificationStatus::kStopped);
  CHECK(padDistance(a.ctl.clipFinal(), Pad{}) == 0.0);
  CHECK(padDistance(a.ctl.baselineClipFinal(), Pad{}) == 0.0);
  CHECK(a.ctl.coefficients() == kNeutralCoefficients);
  EmotionController<Skeleton> sibling = a.ctl.sibling();
  CHECK(sibling.movedFrom());
  movedFromError(sibling.update(a.in, a.clip.frameTime, a.out), "update");
  // The controller it moved to works, and one assigned back makes the moved-from one usable again.
  for (int f = 60; f < 72; ++f) {
    a.clip.poseInto(f % a.clip.frameCount, a.in);
    REQUIRE(b.update(a.in, a.clip.frameTime, a.out).ok());
  }
  a.ctl = std::move(b);
  CHECK_FALSE(a.ctl.movedFrom());
  CHECK(a.frame(72).ok());
}

TEST_CASE("Controller: the transition time is bounded like the settings", "[controller][errors]") {
  Run r;
  CHECK(r.ctl.setTransitionTime(kMaxTransitionSeconds).ok());
  CHECK(r.ctl.setTransitionTime(0.0).ok());
  for (double bad : {1e308, kMaxTransitionSeconds * 1.01, -0.1, std::nan(""), std::numeric_limits<double>::infinity()}) {
    INFO(bad);
    const Status st = r.ctl.setTransitionTime(bad);
    REQUIRE_FALSE(st.ok());
    CHECK_THAT(st.error().message, Catch::Contains("setTransitionTime: must be in [0, 60] s"));
  }
  CHECK(r.ctl.settings().transitionSeconds == 0.0);  // the refused values changed nothing
  ControllerSettings s;
  s.transitionSeconds = 1e308;
  const auto c = EmotionController<Skeleton>::create(r.clip.skeleton, shippedModels(), s);
  REQUIRE_FALSE(c.ok());
  CHECK_THAT(c.error().message, Catch::Contains("ControllerSettings::transitionSeconds must be in [0, 60] s, got 1e+308"));
}

TEST_CASE("Controller: settings errors print whole numbers as whole numbers", "[controller][errors]") {
  ControllerSettings s;
  s.synthesis.minBaselineKeyframes = 61;
  const BvhClip clip = makeSampleWalk();
  const auto c = EmotionController<Skeleton>::create(clip.skeleton, shippedModels(), s);
  REQUIRE_FALSE(c.ok());
  CHECK_THAT(c.error().message, Catch::EndsWith("synthesis.minBaselineKeyframes must be in [1, synthesis.baselineCapacity], got 61"));
}

TEST_CASE("Controller: settings out of range are errors naming the field", "[controller][errors]") {
  const BvhClip clip = makeSampleWalk();
  auto expectError = [&](ControllerSettings settings, const char* field) {
    auto c = EmotionController<Skeleton>::create(clip.skeleton, shippedModels(), settings);
    REQUIRE_FALSE(c.ok());
    CHECK(c.error().code == ErrorCode::kInvalidArgument);
    CHECK_THAT(c.error().message, Catch::Contains(field));
  };
  ControllerSettings s;
  s = {};
  s.transitionSeconds = std::numeric_limits<double>::infinity();
  expectError(s, "transitionSeconds");
  s = {};
  s.transitionSeconds = -1.0;
  expectError(s, "transitionSeconds");
  s = {};
  s.intensity = std::nan("");
  expectError(s, "intensity");
  s = {};
  s.synthesis.baselineCapacity = std::numeric_limits<int>::max();
  expectError(s, "baselineCapacity");
  s = {};
  s.synthesis.baselineCapacity = 0;
  expectError(s, "baselineCapacity");
  s = {};
  s.synthesis.minBaselineKeyframes = 61;
  expectError(s, "minBaselineKeyframes");
  s = {};
  s.expression.rulesShare = -0.1;
  expectError(s, "expression.rulesShare");
  s = {};
  s.expression.effortShare = 1.5;
  expectError(s, "expression.effortShare");
  s = {};
  s.expression.effortShare = std::nan("");
  expectError(s, "expression.effortShare");
  s = {};
  s.expression.rulesReachBack = -0.5;
  expectError(s, "expression.rulesReachBack");
  s = {};
  s.expression.rulesReachBack = std::nan("");
  expectError(s, "expression.rulesReachBack");
  s = {};
  s.synthesis.powell.maxEvaluations = 0;
  expectError(s, "powell.maxEvaluations");
  s = {};
  s.synthesis.powell.maxIterations = -1;
  expectError(s, "powell.maxIterations");
  s = {};
  s.synthesis.powell.lineTolerance = 0.0;
  expectError(s, "powell.lineTolerance");
  s = {};
  s.synthesis.powell.initialStep = std::nan("");
  expectError(s, "powell.initialStep");
  s = {};
  s.ik.arms.softReach = 1.0;
  expectError(s, "BodyIkSettings::arms.softReach");
  s = {};
  s.ik.maxExtraTurnSpeed = -1.0;
  expectError(s, "BodyIkSettings::maxExtraTurnSpeed");
  s = {};
  s.ik.spine.damping = 0.0;
  expectError(s, "JacobianIkSettings::damping");
  CHECK(EmotionController<Skeleton>::create(clip.skeleton, shippedModels(), ControllerSettings{}).ok());
}

TEST_CASE("Controller: many characters on many threads share one bundle", "[controller][threads]") {
  const BvhClip clip = makeSampleWalk();
  const Pad targets[4] = {{-0.6f, -0.4f, -0.3f}, {0.3f, 0.3f, 0.9f}, {-0.5f, 0.8f, 0.9f}, {0.8f, 0.5f, 0.15f}};
  // No Catch2 assertions inside the threads (Catch2 is not thread-safe): report through `ok`.
  const auto prototype = EmotionController<Skeleton>::create(clip.skeleton, shippedModels()).value();
  // Odd characters are siblings of one prototype: its IK tables are then read from several threads.
  auto runOne = [&](int who, Pad& finalPad, bool& ok) {
    auto ctl =
        who % 2 ? Result<EmotionController<Skeleton>>(prototype.sibling()) : EmotionController<Skeleton>::create(clip.skeleton, shippedModels());
    ok = ctl.ok();
    if (!ok) return;
    Pose in(clip.skeleton.jointCount()), out(clip.skeleton.jointCount());
    for (int f = 0; f < 150 && ok; ++f) {
      if (f == 30) ok = ctl->setTargetPAD(targets[who % 4]).ok();
      clip.poseInto(f, in);
      ok = ok && ctl->update(in, clip.frameTime, out).ok();
    }
    finalPad = ctl->clipFinal();
  };
  std::vector<Pad> single(8), threaded(8);
  bool okSingle[8] = {}, okThreaded[8] = {};
  for (int i = 0; i < 8; ++i) runOne(i, single[i], okSingle[i]);
  std::vector<std::thread> pool;
  for (int i = 0; i < 8; ++i) pool.emplace_back([&, i] { runOne(i, threaded[i], okThreaded[i]); });
  for (auto& t : pool) t.join();
  for (int i = 0; i < 8; ++i) {
    CHECK(okSingle[i]);
    CHECK(okThreaded[i]);
    CHECK(threaded[i] == single[i]);  // deterministic, no shared mutable state
  }
}
