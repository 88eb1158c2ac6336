// The streaming gait phase on the procedural walk and on walks built from it: played backwards in
// time (a backward walk), mirrored left for right, turning, and stepping sideways; and on a captured
// walk. Phase 0 is defined as the left ankle leading the travel most, so each case knows its truth.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/analysis/gait_phase.hpp>
#include <eemc/offline/role_track.hpp>
#include <eemc/offline/role_track_variants.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/shared_data.hpp"

namespace {

using namespace eemc;

RoleTrack sampleTrack(double seconds = 12.0) {
  SampleWalkOptions o;
  o.seconds = seconds;
  return roleTrackOf(makeSampleWalk(o)).value();
}

std::vector<PerRole<Vec3>> sampleFrames(double seconds = 12.0) { return sampleTrack(seconds).frames; }

double bodyScale() { return roleTrackOf(makeSampleWalk()).value().bodyScale; }

struct PhaseRun {
  std::vector<double> phase;
  std::vector<double> lead;  // left ankle minus right, along the travel (metres)
  std::vector<bool> stepping;
  double strideSeconds = 0.0;
};

// Runs the estimator; `travel(f)` is the true horizontal travel direction at frame f.
template <class Travel>
PhaseRun run(const std::vector<PerRole<Vec3>>& frames, double dt, Travel travel) {
  GaitPhaseEstimator est(bodyScale());
  PhaseRun r;
  HeadingFrame heading;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const auto& roles = frames[f];
    followHeadingFrame(roles, heading);
    const GaitPhase& p = est.push(roles, heading, f == 0 ? 0.0 : dt);
    r.phase.push_back(p.phase);
    r.stepping.push_back(p.stepping);
    r.lead.push_back(glm::dot(roles[index(Role::kLeftAnkle)] - roles[index(Role::kRightAnkle)], travel(f)));
    r.strideSeconds = p.strideSeconds;
  }
  return r;
}

double circularDistance(double a, double b) {
  double d = std::fmod(std::abs(a - b), 1.0);
  return std::min(d, 1.0 - d);
}

// After the first 3 s: the phase advances every frame by a sensible amount, and at every peak of the
// left foot's lead it is near 0, at every trough near 0.5.
void checkLocked(const PhaseRun& r, double dt, double expectedStride, double tolerance = 0.06) {
  const std::size_t start = static_cast<std::size_t>(3.0 / dt);
  REQUIRE(r.phase.size() > start + 60);
  CHECK(r.strideSeconds == Approx(expectedStride).epsilon(0.08));
  int peaks = 0, troughs = 0;
  for (std::size_t f = start; f + 1 < r.phase.size(); ++f) {
    CHECK(r.stepping[f]);
    double step = r.phase[f + 1] - r.phase[f];
    if (step < 0.0) step += 1.0;
    CHECK(step >= 0.0);
    CHECK(step < 3.0 * dt / expectedStride);
    const bool peak = r.lead[f] > r.lead[f - 1] && r.lead[f] >= r.lead[f + 1];
    const bool trough = r.lead[f] < r.lead[f - 1] && r.lead[f] <= r.lead[f + 1];
    if (peak) {
      ++peaks;
      CHECK(circularDistance(r.phase[f], 0.0) < tolerance);
    }
    if (trough) {
      ++troughs;
      CHECK(circularDistance(r.phase[f], 0.5) < tolerance);
    }
  }
  CHECK(peaks >= 5);
  CHECK(troughs >= 5);
}

Vec3 rotateY(const Vec3& p, double a) { return {std::cos(a) * p.x + std::sin(a) * p.z, p.y, -std::sin(a) * p.x + std::cos(a) * p.z}; }

}  // namespace

TEST_CASE("Gait phase: the procedural walk, forward", "[gait_phase]") {
  const auto frames = sampleFrames();
  const PhaseRun r = run(frames, 1.0 / 30.0, [](std::size_t) { return Vec3(0, 0, 1); });
  checkLocked(r, 1.0 / 30.0, 1.1);
}

TEST_CASE("Gait phase: settled within the first stride and a half, and on the steps from then on", "[gait_phase]") {
  // The layer's phase terms wait for a settled phase, so a late settle leaves the start of every
  // stream (a third of a typical captured clip) without them.
  const double dt = 1.0 / 30.0;
  const PhaseRun r = run(sampleFrames(), dt, [](std::size_t) { return Vec3(0, 0, 1); });
  const auto first = static_cast<std::size_t>(std::find(r.stepping.begin(), r.stepping.end(), true) - r.stepping.begin());
  REQUIRE(first < r.stepping.size());
  CHECK(static_cast<double>(first) * dt <= 1.5);
  for (std::size_t f = std::max<std::size_t>(first, 1); f + 1 < r.phase.size(); ++f) {
    if (r.lead[f] > r.lead[f - 1] && r.lead[f] >= r.lead[f + 1]) CHECK(circularDistance(r.phase[f], 0.0) < 0.08);
    if (r.lead[f] < r.lead[f - 1] && r.lead[f] <= r.lead[f + 1]) CHECK(circularDistance(r.phase[f], 0.5) < 0.08);
  }
}

TEST_CASE("Gait phase: the walk played backwards in time walks backwards", "[gait_phase]") {
  auto frames = sampleFrames();
  std::reverse(frames.begin(), frames.end());
  const PhaseRun r = run(frames, 1.0 / 30.0, [](std::size_t) { return Vec3(0, 0, -1); });
  checkLocked(r, 1.0 / 30.0, 1.1);
}

TEST_CASE("Gait phase: a mirrored walk is half a stride on", "[gait_phase]") {
  const RoleTrack track = sampleTrack();
  const auto& frames = track.frames;
  const std::vector<PerRole<Vec3>> mirrored = mirroredRoleTrack(track).frames;
  const PhaseRun a = run(frames, 1.0 / 30.0, [](std::size_t) { return Vec3(0, 0, 1); });
  const PhaseRun b = run(mirrored, 1.0 / 30.0, [](std::size_t) { return Vec3(0, 0, 1); });
  checkLocked(b, 1.0 / 30.0, 1.1);
  for (std::size_t f = 90; f < frames.size(); ++f) CHECK(circularDistance(a.phase[f] + 0.5, b.phase[f]) < 0.05);
}

TEST_CASE("Gait phase: a turning walk", "[gait_phase]") {
  const RoleTrack track = sampleTrack();
  const double dt = track.frameTime, rate = 0.6;  // rad/s: a full circle every 10 s
  // Each frame's pose is turned about its pelvis and placed along a circle walked at the same speed.
  const std::vector<PerRole<Vec3>> turned = turnedRoleTrack(track, rate).frames;
  const PhaseRun r = run(turned, dt, [&](std::size_t f) { return rotateY(Vec3(0, 0, 1), rate * dt * static_cast<double>(f)); });
  checkLocked(r, dt, 1.1);
}

TEST_CASE("Gait phase: stepping sideways", "[gait_phase]") {
  // The legs' fore-aft swing turned into a side-to-side one, the pelvis travelling to the body's left
  // (+X: the procedural walk faces +Z).
  const auto frames = sampleFrames();
  std::vector<PerRole<Vec3>> side = frames;
  const Role legs[] = {Role::kLeftKnee, Role::kRightKnee, Role::kLeftAnkle, Role::kRightAnkle};
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const Vec3 pelvis = frames[f][index(Role::kPelvis)];
    const Vec3 shift(pelvis.z - frames[0][index(Role::kPelvis)].z, 0.0, -(pelvis.z - frames[0][index(Role::kPelvis)].z));
    for (std::size_t k = 0; k < kRoleCount; ++k) side[f][k] += shift;
    for (Role leg : legs) {
      Vec3& p = side[f][index(leg)];
      const Vec3 rel = frames[f][index(leg)] - pelvis;
      const Vec3 hip = frames[f][index(leg == Role::kLeftKnee || leg == Role::kLeftAnkle ? Role::kLeftHip : Role::kRightHip)] - pelvis;
      p = side[f][index(Role::kPelvis)] + Vec3(hip.x + rel.z, rel.y, 0.0);
    }
  }
  const PhaseRun r = run(side, 1.0 / 30.0, [](std::size_t) { return Vec3(1, 0, 0); });
  checkLocked(r, 1.0 / 30.0, 1.1);
}

TEST_CASE("Gait phase: a captured walk locks to its own steps", "[gait_phase][shared]") {
  const BvhClip clip = readBvhFile(test::sharedClip("dataset-1_walk_normal_001.bvh")).value();
  const RoleTrack track = roleTrackOf(clip).value();
  GaitPhaseEstimator est(track.bodyScale);
  HeadingFrame heading;
  std::vector<double> phase, lead;
  for (std::size_t f = 0; f < track.frames.size(); ++f) {
    const auto& roles = track.frames[f];
    followHeadingFrame(roles, heading);
    phase.push_back(est.push(roles, heading, f == 0 ? 0.0 : track.frameTime).phase);
    lead.push_back(glm::dot(roles[index(Role::kLeftAnkle)] - roles[index(Role::kRightAnkle)], heading.forward));
  }
  int peaks = 0;
  const std::size_t start = static_cast<std::size_t>(2.5 / track.frameTime);
  for (std::size_t f = start; f + 1 < phase.size(); ++f) {
    if (lead[f] > lead[f - 1] && lead[f] >= lead[f + 1] && lead[f] > 0.1) {
      ++peaks;
      CHECK(circularDistance(phase[f], 0.0) < 0.1);
    }
  }
  CHECK(peaks >= 1);
  CHECK(est.current().stepping);
}
