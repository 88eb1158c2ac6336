// The simulated character: the reference loop, a short walk that stays up and tracks its edit, live
// setTargetPAD, determinism, no allocation per control step, refused run lengths. Short runs only; the
// 10 s x every walk x 7 variants acceptance run is `eemc evaluate-physics` (docs/physics.md).
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/offline/sample_motion.hpp>
#include <eemc/physics/physics_simulation.hpp>

#include "support/no_allocation_scope.hpp"
#include "support/shared_data.hpp"
#include "support/shipped_models.hpp"

using namespace eemc;
using namespace eemc::physics;
using eemc::test::readSharedClip;

TEST_CASE("Physics: the loop is inside the clip and the root is carried forward at each wrap", "[physics]") {
  const BvhClip clip = readSharedClip();
  auto ref = LoopedReference<Skeleton>::create(clip);
  REQUIRE(ref.ok());
  CHECK(ref->loopStartFrame() >= 0);
  CHECK(ref->loopEndFrame() < clip.frameCount);
  CHECK(ref->loopDuration() >= 0.8);
  Pose a(clip.skeleton.jointCount()), b(clip.skeleton.jointCount());
  const double D = ref->loopDuration();
  ref->sample(D - 1e-9, a);
  ref->sample(D, b);
  // Just across the wrap the pelvis is where it was just before (horizontally), not back at the start.
  std::vector<Vec3> wa(a.jointCount()), wb(a.jointCount());
  std::vector<Quat> ra(a.jointCount()), rb(a.jointCount());
  forwardKinematics(clip.skeleton, a, wa, ra);
  forwardKinematics(clip.skeleton, b, wb, rb);
  const int pelvis = clip.skeleton.roleJoint(Role::kPelvis);
  CHECK(std::hypot(wa[pelvis].x - wb[pelvis].x, wa[pelvis].z - wb[pelvis].z) < 0.15);
  ref->sample(0.0, b);
  forwardKinematics(clip.skeleton, b, wb, rb);
  ref->sample(3 * D, a);
  forwardKinematics(clip.skeleton, a, wa, ra);
  CHECK(std::hypot(wa[pelvis].x - wb[pelvis].x, wa[pelvis].z - wb[pelvis].z) > 1.0);  // it walked on
}

TEST_CASE("Physics: a short walk stays up, tracks its target, and the edit reaches the PD", "[physics][shared-data]") {
  const BvhClip clip = readSharedClip();
  PhysicsRunSettings rs;
  rs.seconds = 3.0;
  auto base = simulateClip(clip, test::shippedModels(), std::nullopt, rs);
  REQUIRE(base.ok());
  CHECK_FALSE(base->stats.fell);
  CHECK(base->stats.trackingErrorDeg < 15.0);
  CHECK(base->motion.frameCount == 91);
  CHECK(base->motion.frameTime == Approx(1.0 / 30.0));
  auto sad = simulateClip(clip, test::shippedModels(), findEmotionPreset("Sad")->pad, rs);
  REQUIRE(sad.ok());
  CHECK_FALSE(sad->stats.fell);
  // The simulated motion differs from the unedited simulation (the edit is in the control loop).
  CHECK(sad->motion.values != base->motion.values);
  // Read over 8 s, not 3: the edit is synthesised from the baseline's keyframes and blends in over the
  // first seconds (at 3 s its own PD-target stream does not read as Sad yet). `eemc evaluate-physics`
  // measures every walk over 10 s.
  PhysicsRunSettings longer = rs;
  longer.seconds = 8.0;
  auto base8 = simulateClip(clip, test::shippedModels(), std::nullopt, longer);
  auto sad8 = simulateClip(clip, test::shippedModels(), findEmotionPreset("Sad")->pad, longer);
  REQUIRE(base8.ok());
  REQUIRE(sad8.ok());
  const Pad target = findEmotionPreset("Sad")->pad;
  CHECK(padDistance(sad8->simulatedPad, target) < padDistance(base8->simulatedPad, target));
}

TEST_CASE("Physics: deterministic, bit for bit", "[physics][shared-data]") {
  const BvhClip clip = readSharedClip();
  PhysicsRunSettings rs;
  rs.seconds = 1.5;
  const Pad target = findEmotionPreset("Angry")->pad;
  auto a = simulateClip(clip, test::shippedModels(), target, rs);
  auto b = simulateClip(clip, test::shippedModels(), target, rs);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(writeBvhString(a->motion) == writeBvhString(b->motion));
  CHECK(a->motion.values == b->motion.values);
}

TEST_CASE("Physics: setTargetPAD works live during the simulation", "[physics][shared-data]") {
  const BvhClip clip = readSharedClip();
  auto sim = PhysicsSimulation<Skeleton>::create(clip, test::shippedModels());
  REQUIRE(sim.ok());
  PhysicsSimulation<Skeleton>& s = **sim;
  REQUIRE(s.prepareBaseline().ok());
  for (int i = 0; i < 30; ++i) REQUIRE(s.step().ok());
  CHECK_FALSE(s.controller().lastFrame().edited);
  REQUIRE(s.setTargetPAD(findEmotionPreset("Sad")->pad).ok());
  for (int i = 0; i < 45; ++i) REQUIRE(s.step().ok());  // synthesis (6 stages) + the 0.5 s blend
  CHECK(s.controller().lastFrame().edited);
  CHECK(s.controller().synthesisStatus() == SynthesisStatus::kReady);
  // The PD target is the edited pose, not the reference.
  CHECK(s.targetPoses().back().rotations != s.targetPoses().front().rotations);
  CHECK_FALSE(s.stats().fell);
  CHECK_FALSE(s.setTargetPAD(Pad{2.0f, 0.0f, 0.0f}).ok());
}

TEST_CASE("Physics: a control step with an edit allocates nothing once warmed up (recording off)", "[physics][alloc]") {
  const BvhClip clip = readSharedClip();
  auto sim = PhysicsSimulation<Skeleton>::create(clip, test::shippedModels());
  REQUIRE(sim.ok());
  PhysicsSimulation<Skeleton>& s = **sim;
  REQUIRE(s.prepareBaseline().ok());
  s.setRecording(false);
  REQUIRE(s.setTargetPAD(findEmotionPreset("Angry")->pad).ok());
  for (int i = 0; i < 90; ++i) REQUIRE(s.step().ok());  // synthesis, the blend, contacts of both feet
  REQUIRE(s.controller().synthesisStatus() == SynthesisStatus::kReady);
  std::uint64_t allocations = 0;
  bool ok = true;
  {
    eemc_test::NoAllocationScope scope;
    for (int i = 0; i < 60; ++i) ok = ok && s.step().ok();
    allocations = scope.allocations();
  }
  CHECK(ok);
  CHECK_FALSE(s.stats().fell);
  if (eemc_test::allocationCountingAvailable()) CHECK(allocations == 0);
}

TEST_CASE("Physics: a run shorter than one recorded frame, or longer than an hour, is refused", "[physics][errors]") {
  const BvhClip clip = makeSampleWalk();
  for (const double seconds : {1e-9, 0.0, -1.0, 3601.0, std::nan("")}) {
    INFO(seconds);
    PhysicsRunSettings settings;
    settings.seconds = seconds;
    auto sim = PhysicsSimulation<Skeleton>::create(clip, test::shippedModels(), settings);
    REQUIRE_FALSE(sim.ok());
    CHECK_THAT(sim.error().message, Catch::Contains("physics: seconds must be in"));
  }
}

namespace {
// The character as it was before the feet, the weight, the servos' velocity and balance were its own:
// towed along the reference path by a stiff residual on pose-only servos.
PhysicsSettings towedOnServos(PhysicsSettings p) {
  p.rootFollowsFeetRate = 0.0;
  p.legSupport = false;
  p.targetVelocity = false;
  p.stanceHipPelvisWeight = p.swingThighWorldWeight = 0.0;
  p.footPlacementPosition = p.footPlacementVelocity = 0.0;
  p.rootLinearOmega = 10.0;
  return p;
}
}  // namespace

TEST_CASE("Physics: with the root following the planted feet and the legs carrying the weight, feet plant and lift", "[physics][shared-data]") {
  // Towed along the reference path on servos alone, the body sags and its feet glide along the floor
  // (measured: 1.2 m/s in contact, 3 cm of lift, against the edit's 0.5 m/s and 12 cm).
  const BvhClip clip = readSharedClip();
  PhysicsRunSettings rs;
  rs.seconds = 6.0;
  auto now = simulateClip(clip, test::shippedModels(), std::nullopt, rs);
  REQUIRE(now.ok());
  PhysicsRunSettings towed = rs;
  towed.physics = towedOnServos(rs.physics);
  auto old = simulateClip(clip, test::shippedModels(), std::nullopt, towed);
  REQUIRE(old.ok());
  INFO("planted slide " << now->footSlide << " m/s (towed " << old->footSlide << ", kinematic " << now->footSlideTarget << "); clearance "
                        << now->footClearance << " m (towed " << old->footClearance << ", kinematic " << now->footClearanceTarget << "); residual "
                        << now->stats.residualForceMean / now->bodyWeight << " body weights (towed " << old->stats.residualForceMean / old->bodyWeight
                        << ")");
  CHECK_FALSE(now->stats.fell);
  CHECK(now->footSlide <= 2.0 * now->footSlideTarget);
  CHECK(now->footClearance >= 0.6 * now->footClearanceTarget);
  CHECK(old->footSlide > 2.0 * old->footSlideTarget);
  CHECK(old->footClearance < 0.6 * old->footClearanceTarget);
  CHECK(now->stats.residualForceMean < 0.85 * old->stats.residualForceMean);
  // Settings out of range are refused, naming what is allowed.
  PhysicsRunSettings bad = rs;
  bad.physics.rootFollowsFeetRate = -1.0;
  auto refused = simulateClip(clip, test::shippedModels(), std::nullopt, bad);
  REQUIRE_FALSE(refused.ok());
  CHECK_THAT(refused.error().message, Catch::Contains("rootFollowsFeetRate"));
}

TEST_CASE("Physics: servos that track the target's velocity follow the walk closely", "[physics][shared-data]") {
  // Aiming at the pose alone, a servo lags a moving target by Kd / Kp (0.1 s) times its speed: the
  // knees straighten 40 deg late before heel strike and the feet land short.
  const BvhClip clip = readSharedClip();
  PhysicsRunSettings rs;
  rs.seconds = 6.0;
  auto with = simulateClip(clip, test::shippedModels(), std::nullopt, rs);
  PhysicsRunSettings poseOnly = rs;
  poseOnly.physics.targetVelocity = false;
  auto without = simulateClip(clip, test::shippedModels(), std::nullopt, poseOnly);
  REQUIRE(with.ok());
  REQUIRE(without.ok());
  INFO("tracking error " << with->stats.trackingErrorDeg << " deg (pose only " << without->stats.trackingErrorDeg << ")");
  CHECK(with->stats.trackingErrorDeg < 0.5 * without->stats.trackingErrorDeg);
  CHECK(with->stats.residualForceMean < 0.75 * without->stats.residualForceMean);
}

TEST_CASE("Physics: with the residual capped at a quarter of body weight the balance feedback keeps the body up", "[physics][shared-data]") {
  // Measured on this walk, Afraid (a hunched, fast edit): without the stance hips holding the pelvis
  // and the swing foot placed by the body's error, its trunk folds over at 3.5 s.
  const BvhClip clip = readSharedClip("dataset-2_walk_normal_001.bvh");
  PhysicsRunSettings rs;
  rs.seconds = 10.0;
  rs.physics.rootMaxForceBodyWeights = rs.physics.rootMaxTorqueBodyWeights = 0.25;
  const Pad afraid = findEmotionPreset("Afraid")->pad;
  auto with = simulateClip(clip, test::shippedModels(), afraid, rs);
  REQUIRE(with.ok());
  PhysicsRunSettings none = rs;
  none.physics.stanceHipPelvisWeight = none.physics.swingThighWorldWeight = 0.0;
  none.physics.footPlacementPosition = none.physics.footPlacementVelocity = 0.0;
  auto without = simulateClip(clip, test::shippedModels(), afraid, none);
  REQUIRE(without.ok());
  INFO("residual " << with->stats.residualForceMean / with->bodyWeight << " body weights; without balance: fell " << without->stats.fell << " at "
                   << without->stats.fellTime << " s (" << without->stats.fellReason << ")");
  CHECK_FALSE(with->stats.fell);
  CHECK(with->stats.residualForceMax <= 0.25 * with->bodyWeight * 1.0001);
  CHECK(with->stats.residualForceMean < 0.15 * with->bodyWeight);
  CHECK(without->stats.fell);
  // Out of range is refused, naming the fields.
  for (auto bad : {+[](PhysicsSettings& p) { p.stanceHipPelvisWeight = 1.5; }, +[](PhysicsSettings& p) { p.swingThighWorldWeight = -0.1; },
                   +[](PhysicsSettings& p) { p.stanceHipGainScale = 0.0; }, +[](PhysicsSettings& p) { p.footPlacementVelocity = std::nan(""); }}) {
    PhysicsRunSettings b = rs;
    bad(b.physics);
    auto refused = simulateClip(clip, test::shippedModels(), std::nullopt, b);
    REQUIRE_FALSE(refused.ok());
    CHECK_THAT(refused.error().message, Catch::Contains("stanceHip") || Catch::Contains("swingThigh") || Catch::Contains("footPlacement"));
  }
}

namespace {
// From `from` seconds on, the target pitches the whole body 90 deg about a horizontal axis through the
// root, all at once: no body follows that in one control step.
class SuddenPitchPolicy final : public MotionPolicy<Skeleton> {
 public:
  explicit SuddenPitchPolicy(double from) : from_(from) {}
  Status act(const PolicyContext<Skeleton>& c, Pose& target) override {
    std::copy(c.reference.translations.begin(), c.reference.translations.end(), target.translations.begin());
    std::copy(c.reference.rotations.begin(), c.reference.rotations.end(), target.rotations.begin());
    if (c.time >= from_) target.rotations[0] = glm::normalize(axisAngle(Vec3(1, 0, 0), degToRad(90.0)) * target.rotations[0]);  // Y up
    return {};
  }
  const char* name() const override { return "sudden pitch"; }

 private:
  double from_;
};
}  // namespace

TEST_CASE("Physics: a trunk far from the target's counts as a fall, whatever the pelvis's height", "[physics][shared-data]") {
  const BvhClip clip = readSharedClip();
  PhysicsRunSettings rs;
  rs.seconds = 2.0;
  auto r = simulateClip(clip, test::shippedModels(), std::nullopt, rs, std::make_unique<SuddenPitchPolicy>(1.0));
  REQUIRE(r.ok());
  INFO(r->stats.fellReason << " at " << r->stats.fellTime << " s; pelvis at least " << r->stats.minPelvisHeight << " m");
  CHECK(r->stats.fell);
  CHECK(r->stats.fellTime >= 1.0);
  CHECK_THAT(r->stats.fellReason, Catch::Contains("trunk"));
  auto straight = simulateClip(clip, test::shippedModels(), std::nullopt, rs);
  REQUIRE(straight.ok());
  CHECK_FALSE(straight->stats.fell);
}
