// The effort extension: its per-window feature model, its Powell fit, its switch in the controller.
#include <cmath>
#include <memory>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/edit/effort_extension.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/offline/clip_restyler.hpp>
#include <eemc/offline/lma_clip_features.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/shared_data.hpp"
#include "support/shipped_models.hpp"

using namespace eemc;

namespace {

using test::shippedModels;

// Streams a role track the way the controller does: tracker and recorder beside an extractor fed the
// unmodified roles, and a second extractor fed the roles moved by exactly (e - 1) x the shift.
struct EffortStream {
  std::vector<EffortWindow> windows;
  std::vector<LmaKeyframe> baseline, scaled;
};

EffortStream streamWithEffort(const RoleTrack& track, double e) {
  EffortStream out;
  auto a = LmaFeatureExtractor::create(track.bodyScale, track.restSpine).value();
  auto b = a;
  EffortTracker tracker;
  EffortWindowRecorder recorder;
  HeadingFrame heading;
  for (std::size_t f = 0; f < track.frames.size(); ++f) {
    const PerRole<Vec3>& roles = track.frames[f];
    const double dt = f == 0 ? 0.0 : track.frameTime;
    followHeadingFrame(roles, heading);
    PerRole<Vec3> local;
    for (std::size_t r = 0; r < kRoleCount; ++r) local[r] = heading.toLocal(roles[r]);
    tracker.update(local, roles[index(Role::kPelvis)].y, dt);
    std::array<Vec3, 3> pos, shift;
    PerRole<Vec3> moved = roles;
    for (std::size_t i = 0; i < 3; ++i) {
      const std::size_t role = i < 2 ? i : 4;
      pos[i] = roles[index(kEffortRoles[role])];
      shift[i] = tracker.worldShiftPerUnit(role, heading);
      moved[index(kEffortRoles[role])] += (e - 1.0) * shift[i];
    }
    if (f == 0) recorder.start(pos, shift);
    const auto ka = a.push(roles, dt);
    const auto kb = b.push(moved, dt);
    REQUIRE(ka.ok());
    REQUIRE(kb.ok());
    REQUIRE(*ka == *kb);
    if (*ka) {
      const LmaKeyframe& k = a.keyframe();
      out.windows.push_back(recorder.close(pos, shift, k.tEnd - k.tStart, track.bodyScale));
      out.baseline.push_back(k);
      out.scaled.push_back(b.keyframe());
    }
  }
  return out;
}

}  // namespace

TEST_CASE("Effort: the per-window model reproduces the extractor's speeds and accelerations for any e", "[effort]") {
  const BvhClip clip = readBvhFile(test::sharedClip("dataset-1_walk_normal_001.bvh")).value();
  const RoleTrack track = roleTrackOf(clip).value();
  for (double e : {1.0, 0.4, 1.5}) {
    const EffortStream s = streamWithEffort(track, e);
    REQUIRE(s.windows.size() > 20);
    double worst = 0.0, largestChange = 0.0;
    for (std::size_t w = 0; w < s.windows.size(); ++w) {
      const auto model = effortFeatures(e, s.windows[w]);
      for (std::size_t k = 0; k < kEffortFeatures.size(); ++k) {
        const int j = kEffortFeatures[k];
        worst = std::max(worst, std::abs(model[k] - s.scaled[w].features[j]) / (1e-3 + std::abs(s.scaled[w].features[j])));
        largestChange = std::max(largestChange, std::abs(double(s.scaled[w].features[j]) - s.baseline[w].features[j]));
      }
    }
    INFO("e = " << e << ": worst relative model error " << worst << ", largest feature change " << largestChange);
    CHECK(worst < 1e-5);  // float rounding of the extractor's output
    if (e == 1.0)
      CHECK(largestChange == 0.0);
    else
      CHECK(largestChange > 0.05);  // effort moves these features visibly
  }
}

TEST_CASE("Effort: Powell's fit is the minimum of the objective, and e below 1 damps the accelerations", "[effort]") {
  const BvhClip clip = readBvhFile(test::sharedClip("dataset-1_walk_normal_002.bvh")).value();
  const RoleTrack track = roleTrackOf(clip).value();
  const EffortStream s = streamWithEffort(track, 0.6);
  // Target: the mean of the e = 0.6 motion's features, which e = 0.6 reproduces exactly.
  LmaFeatureVector target{};
  for (const LmaKeyframe& k : s.scaled)
    for (std::size_t j = 0; j < kLmaFeatureCount; ++j) target[j] += k.features[j] / static_cast<float>(s.scaled.size());
  const auto sigma = shippedModels()->standardiser().scale();
  std::array<double, kLmaFeatureCount> sg{};
  for (std::size_t j = 0; j < kLmaFeatureCount; ++j) sg[j] = sigma[j];
  PowellMinimizer powell(1);
  double e = 1.0;
  auto objective = [&](std::span<const double> x) { return effortError(x[0], s.windows, target, sg); };
  powell.minimize(objective, std::span<double>(&e, 1));
  double bestGrid = 1.0, bestValue = 1e300;
  for (double x = 0.0; x <= 2.0; x += 1e-4)
    if (const double v = effortError(x, s.windows, target, sg); v < bestValue) bestValue = v, bestGrid = x;
  INFO("Powell " << e << ", grid " << bestGrid);
  CHECK(std::abs(e - bestGrid) < 2e-3);
  CHECK(e == Approx(0.6).margin(1e-3));
  double before = 0.0, after = 0.0;
  for (std::size_t w = 0; w < s.windows.size(); ++w) {
    before += s.baseline[w].features[20] + s.baseline[w].features[21];
    after += s.scaled[w].features[20] + s.scaled[w].features[21];
  }
  CHECK(after < 0.8 * before);
}

TEST_CASE("Effort: switchable in the controller; off leaves the rule coefficients as they were", "[effort][controller]") {
  const BvhClip clip = makeSampleWalk();
  int changed = 0;
  for (const char* name : {"Sad", "Happy", "Angry", "Tired"}) {
    const Pad target = findEmotionPreset(name)->pad;
    // Rules only: with the expression layer the rules, and the effort with them, act at a quarter of
    // their strength, and the layer's own arm carriage decides the wrists' accelerations.
    ControllerSettings on, off;
    on.expression.enabled = off.expression.enabled = false;
    off.synthesis.fitEffort = false;
    const RestyleResult a = restyleClip(clip, shippedModels(), target, on).value();
    const RestyleResult b = restyleClip(clip, shippedModels(), target, off).value();
    INFO(name << ": effort " << a.effort);
    CHECK(b.effort == 1.0);
    CHECK(a.coefficients == b.coefficients);
    CHECK(a.effort >= kEffortMin);
    CHECK(a.effort <= kEffortMax);
    changed += a.effort != 1.0;
    // The edited wrists' accelerations move the way the coefficient says.
    const auto fa = extractClipFeatures(a.clip).value(), fb = extractClipFeatures(b.clip).value();
    double accA = 0.0, accB = 0.0;
    for (std::size_t w = 2; w < fa.size(); ++w) accA += fa[w].features[20] + fa[w].features[21], accB += fb[w].features[20] + fb[w].features[21];
    if (std::abs(a.effort - 1.0) > 0.1) CHECK((accA - accB) * (a.effort - 1.0) > 0.0);
  }
  CHECK(changed >= 3);
}
