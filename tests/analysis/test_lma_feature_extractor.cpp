// LmaFeatureExtractor on synthetic role trajectories: analytic cases, window rules, validation,
// invariances, allocation, and agreement with the naive oracle of lma_reference.hpp.
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/analysis/lma_feature_extractor.hpp>

#include "support/alloc_counter.hpp"
#include "support/lma_reference.hpp"
#include "support/lma_test_motion.hpp"

using eemc::LmaFeatureExtractor;
using eemc::LmaKeyframe;
using eemc::Role;
using eemc::Vec3;
using lma_test::at;
using lma_test::Frame;

namespace {

std::vector<LmaKeyframe> run(const std::vector<Frame>& frames, const std::vector<double>& dts, double L) {
  auto ex = LmaFeatureExtractor::create(L);
  REQUIRE(ex.ok());
  std::vector<LmaKeyframe> out;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    auto r = ex->push(frames[i], dts[i]);
    REQUIRE(r.ok());
    if (*r) out.push_back(ex->keyframe());
  }
  return out;
}

std::vector<LmaKeyframe> runUniform(const std::vector<Frame>& frames, double dt, double L) {
  return run(frames, std::vector<double>(frames.size(), dt), L);
}

// |a − b| ≤ rel·max(|a|, |b|), with an absolute floor for values that are exactly zero in theory.
bool closeRel(double a, double b, double rel, double absFloor = 1e-9) {
  return std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b)) + absFloor;
}

// Largest relative deviation over all features of matched keyframes (printed by the tests).
double maxRelDiff(const std::vector<LmaKeyframe>& a, const std::vector<LmaKeyframe>& b, double absFloor = 1e-9) {
  double worst = 0.0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k)
    for (std::size_t i = 0; i < eemc::kLmaFeatureCount; ++i) {
      const double x = a[k].features[i], y = b[k].features[i];
      const double m = std::max({std::abs(x), std::abs(y), absFloor});
      worst = std::max(worst, std::abs(x - y) / m);
    }
  return worst;
}

}  // namespace

TEST_CASE("LMA: rigid body at constant velocity gives exact speeds, zero acceleration after window 1", "[lma]") {
  const Vec3 v(0.4, 0.05, -1.1);  // m/s
  const double dt = 1.0 / 30.0;
  const double L = lma_test::standingBodyScale();
  std::vector<Frame> frames;
  for (int i = 0; i < 61; ++i) frames.push_back(lma_test::transformed(lma_test::standingPose(), 0.0, v * (i * dt), 1.0));
  const auto keys = runUniform(frames, dt, L);
  REQUIRE(keys.size() == 12);
  const double speed = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z) / L;
  const double stride = std::sqrt(0.24 * 0.24) / L;  // ankles at ±0.12 lateral, same height and depth
  for (std::size_t k = 0; k < keys.size(); ++k) {
    INFO("keyframe " << k);
    const auto& f = keys[k].features;
    for (int j = 15; j <= 19; ++j) CHECK(closeRel(f[j], speed, 1e-6));
    if (k == 0) {
      // v_prev = 0: the first window's acceleration is the speed over the window duration.
      const double T = keys[0].tEnd - keys[0].tStart;
      CHECK(T == Approx(5.0 / 30.0).epsilon(1e-12));
      for (int j = 20; j <= 24; ++j) CHECK(closeRel(f[j], speed / T, 1e-6));
    } else {
      for (int j = 20; j <= 24; ++j) CHECK(std::abs(f[j]) < 1e-9);
    }
    CHECK(closeRel(f[3], stride, 1e-6));
  }
}

TEST_CASE("LMA: static pose gives zero speeds and accelerations, constant geometry", "[lma]") {
  const Frame p = lma_test::standingPose();
  const double L = lma_test::standingBodyScale();
  const auto keys = runUniform(std::vector<Frame>(40, p), 1.0 / 30.0, L);
  REQUIRE(keys.size() == 7);
  const auto q = lma_ref::sampleValues(p);
  for (const auto& k : keys) {
    for (int j = 15; j <= 24; ++j) CHECK(k.features[j] == 0.0f);
    CHECK(closeRel(k.features[8], q[8] / L, 1e-6));  // chest-pelvis
    CHECK(closeRel(k.features[10], q[10] / (L * L * L), 1e-6));
    CHECK(closeRel(k.features[0], 0.52 / L, 1e-6));  // wrists at ±0.26 lateral, same height/depth
  }
}

TEST_CASE("LMA: triangle areas of known triangles", "[lma]") {
  Frame p = lma_test::standingPose();
  at(p, Role::kLeftWrist) = {0.4, 1.0, 0.0};
  at(p, Role::kRightWrist) = {-0.4, 1.0, 0.0};
  at(p, Role::kNeck) = {0.0, 1.6, 0.0};  // base 0.8, height 0.6: area 0.24
  at(p, Role::kLeftAnkle) = {0.15, 0.0, 0.3};
  at(p, Role::kRightAnkle) = {-0.15, 0.0, -0.3};
  at(p, Role::kPelvis) = {0.0, 1.0, 0.0};  // base sqrt(0.45), pelvis 1 m from that line
  const double L = 0.9;
  for (double yaw : {0.0, 0.8, -2.4}) {
    const Frame q = lma_test::transformed(p, yaw, Vec3(3.0, 0.0, -2.0), 1.0);
    const auto keys = runUniform(std::vector<Frame>(11, q), 1.0 / 30.0, L);
    REQUIRE(keys.size() == 2);
    CHECK(closeRel(keys[1].features[13], 0.24 / (L * L), 1e-6));
    CHECK(closeRel(keys[1].features[14], 0.5 * std::sqrt(0.45) / (L * L), 1e-6));
  }
}

TEST_CASE("LMA: axis-aligned boxes in the heading frame have the known volumes", "[lma]") {
  // Local heading coordinates (lateral = right, up, forward); right hip at +lateral.
  Frame local;
  at(local, Role::kPelvis) = {0.0, 1.0, 0.0};
  at(local, Role::kLeftHip) = {-0.1, 0.95, 0.0};
  at(local, Role::kRightHip) = {0.1, 0.95, 0.0};
  at(local, Role::kLeftKnee) = {-0.12, 0.5, 0.1};
  at(local, Role::kRightKnee) = {0.12, 0.5, -0.05};
  at(local, Role::kLeftAnkle) = {-0.15, 0.05, 0.2};
  at(local, Role::kRightAnkle) = {0.14, 0.08, -0.1};
  at(local, Role::kChest) = {0.0, 1.3, 0.05};
  at(local, Role::kNeck) = {0.0, 1.6, 0.03};
  at(local, Role::kLeftShoulder) = {-0.2, 1.5, 0.0};
  at(local, Role::kRightShoulder) = {0.2, 1.5, 0.0};
  at(local, Role::kLeftElbow) = {-0.25, 1.2, 0.0};
  at(local, Role::kRightElbow) = {0.25, 1.2, 0.0};
  at(local, Role::kLeftWrist) = {-0.3, 0.9, 0.25};
  at(local, Role::kRightWrist) = {0.28, 1.0, -0.12};
  // Extents read off the literals above.
  const double total = (0.28 + 0.3) * (1.6 - 0.05) * (0.25 + 0.12);
  const double lower = (0.14 + 0.15) * (1.0 - 0.05) * (0.2 + 0.1);
  const double upper = (0.28 + 0.3) * (1.6 - 0.9) * (0.25 + 0.12);
  const double L = 1.1;
  for (double yaw : {0.0, 0.7, 2.0, -1.3}) {
    const eemc::Quat q = eemc::axisAngle({0, 1, 0}, yaw);
    Frame world;
    for (std::size_t r = 0; r < eemc::kRoleCount; ++r) world[r] = Vec3(5.0, 0.2, 1.0) + q * local[r];
    const auto keys = runUniform(std::vector<Frame>(6, world), 1.0 / 30.0, L);
    REQUIRE(keys.size() == 1);
    INFO("yaw " << yaw);
    CHECK(closeRel(keys[0].features[10], total / (L * L * L), 1e-6));
    CHECK(closeRel(keys[0].features[11], lower / (L * L * L), 1e-6));
    CHECK(closeRel(keys[0].features[12], upper / (L * L * L), 1e-6));
  }
}

TEST_CASE("LMA: means and maxima run over exactly the samples of (t_start, t_end]", "[lma]") {
  // Sample i encodes i in the left hand–hip distance (1 + 0.01 i) and a scrambled stride.
  auto strideOf = [](int i) { return 0.5 + 0.1 * ((i * 7) % 5); };
  std::vector<Frame> frames;
  for (int i = 0; i < 31; ++i) {
    Frame p = lma_test::standingPose();
    at(p, Role::kLeftWrist) = at(p, Role::kPelvis) + Vec3(0.0, 0.0, 1.0 + 0.01 * i);
    at(p, Role::kLeftAnkle) = {0.5 * strideOf(i), 0.05, 0.0};
    at(p, Role::kRightAnkle) = {-0.5 * strideOf(i), 0.05, 0.0};
    frames.push_back(p);
  }
  const auto keys = runUniform(frames, 1.0 / 30.0, 1.0);
  REQUIRE(keys.size() == 6);
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const int first = k == 0 ? 0 : 5 * static_cast<int>(k) + 1;  // window 1 includes its start sample
    const int last = 5 * static_cast<int>(k) + 5;
    double sum = 0, mx = 0;
    for (int i = first; i <= last; ++i) {
      sum += 1.0 + 0.01 * i;
      mx = std::max(mx, strideOf(i));
    }
    INFO("keyframe " << k);
    CHECK(keys[k].sampleCount == last - first + 1);
    CHECK(closeRel(keys[k].features[1], sum / (last - first + 1), 1e-6));
    CHECK(closeRel(keys[k].features[3], mx, 1e-6));
  }
}

TEST_CASE("LMA: 30 Hz with frame time 0.0333333 gives one keyframe every 5 frames over 10,000 frames", "[lma][windows]") {
  const double dt = 0.0333333;
  const Frame p = lma_test::standingPose();
  auto ex = LmaFeatureExtractor::create(1.0);
  REQUIRE(ex.ok());
  double t = 0.0;
  std::vector<int> endFrames;
  for (int i = 0; i < 10000; ++i) {
    if (i > 0) t += dt;
    auto r = ex->push(p, dt);
    REQUIRE(r.ok());
    if (*r) {
      endFrames.push_back(i);
      const auto& k = ex->keyframe();
      REQUIRE(k.tEnd == t);
      REQUIRE(k.boundary == static_cast<std::int64_t>(endFrames.size()));
    }
  }
  REQUIRE(endFrames.size() == 1999);  // frames 5, 10, ..., 9995; 9996..9999 are an incomplete window
  for (std::size_t k = 0; k < endFrames.size(); ++k) REQUIRE(endFrames[k] == 5 * static_cast<int>(k + 1));
}

TEST_CASE("LMA: window ends are the samples nearest to w/6 s at any rate", "[lma][windows]") {
  struct Case {
    double dt;
    int framesPerKey;
  };  // framesPerKey 0: not an integer, check the rule only
  for (Case c :
       {Case{1.0 / 30.0, 5}, Case{0.0166667, 10}, Case{0.00833333, 20}, Case{0.0416667, 4}, Case{0.02, 0}, Case{1.0 / 90.0, 15}, Case{0.0123, 0}}) {
    INFO("dt " << c.dt);
    const int n = static_cast<int>(40.0 / c.dt);
    std::vector<double> times(n, 0.0);
    for (int i = 1; i < n; ++i) times[i] = times[i - 1] + c.dt;
    const auto keys = runUniform(std::vector<Frame>(n, lma_test::standingPose()), c.dt, 1.0);
    std::size_t expectCount = 0;
    // Independent scan: the first sample with t ≥ b − dt/2.
    for (int w = 1, i = 1;; ++w) {
      while (i < n && !(times[i] >= w / 6.0 - c.dt / 2)) ++i;
      if (i >= n) break;
      REQUIRE(expectCount < keys.size());
      CHECK(keys[expectCount].tEnd == times[i]);
      CHECK(std::abs(keys[expectCount].tEnd - w / 6.0) <= c.dt / 2 + 1e-9);
      if (c.framesPerKey) CHECK(i == c.framesPerKey * w);
      ++expectCount;
      ++i;
    }
    CHECK(keys.size() == expectCount);
    CHECK(expectCount >= 239);  // 40 s of motion: about 240 windows
  }
}

TEST_CASE("LMA: irregular steps follow the nearest-sample rule; a boundary inside one step is skipped", "[lma][windows]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(0.4, 1.6);
  std::vector<double> dts(3000), times(3000, 0.0);
  for (std::size_t i = 0; i < dts.size(); ++i) {
    dts[i] = jitter(rng) / 30.0;
    if (i) times[i] = times[i - 1] + dts[i];
  }
  const auto frames = std::vector<Frame>(dts.size(), lma_test::standingPose());
  const auto keys = run(frames, dts, 1.0);
  std::size_t k = 0;
  std::int64_t w = 1;
  double start = 0.0;
  for (std::size_t i = 1; i < times.size(); ++i) {
    if (!(times[i] >= w / 6.0 - dts[i] / 2)) continue;
    REQUIRE(k < keys.size());
    CHECK(keys[k].tStart == start);
    CHECK(keys[k].tEnd == times[i]);
    CHECK(keys[k].boundary == w);
    start = times[i];
    ++k;
    ++w;
    while (times[i] >= w / 6.0 - dts[i] / 2) ++w;
  }
  CHECK(k == keys.size());

  // Tiny steps up to just before 1/6 s, then one long step over both the 1/6 and 2/6 thresholds.
  auto ex = LmaFeatureExtractor::create(1.0);
  REQUIRE(ex.ok());
  REQUIRE(!*ex->push(lma_test::standingPose(), 0.0));
  for (int i = 0; i < 100; ++i) REQUIRE(!*ex->push(lma_test::standingPose(), 0.001));  // t = 0.1
  auto r = ex->push(lma_test::standingPose(), 0.16);                                   // t = 0.26 ≥ 2/6 − 0.08
  REQUIRE(r.ok());
  REQUIRE(*r);
  CHECK(ex->keyframe().boundary == 1);
  bool emitted = false;
  while (!emitted) {
    auto s = ex->push(lma_test::standingPose(), 0.01);
    REQUIRE(s.ok());
    emitted = *s;
  }
  CHECK(ex->keyframe().boundary == 3);  // boundary 2 was passed inside the long step
  CHECK(ex->keyframe().tStart == Approx(0.26));
  CHECK(ex->keyframe().tEnd >= 3.0 / 6.0 - 0.005);
}

TEST_CASE("LMA: bad input is rejected and leaves the extractor unchanged", "[lma][validation]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const double dt = 1.0 / 30.0;
  const auto clip = lma_test::gaitClip(40, dt);

  SECTION("body scale") {
    for (double L : {0.0, -1.0, nan, inf}) CHECK(!LmaFeatureExtractor::create(L).ok());
    auto ex = LmaFeatureExtractor::create(0.9);
    REQUIRE(ex.ok());
    REQUIRE(ex->push(clip[0], dt).ok());
    const auto s = ex->reset(-2.0);
    REQUIRE(!s.ok());
    CHECK(s.error().message.find("body scale") != std::string::npos);
    CHECK(ex->bodyScale() == 0.9);
    CHECK(ex->sampleCount() == 1);
  }

  // Feeds the clip, injecting `bad` before sample `at`; the result must equal the clean run.
  auto checkRejected = [&](int atSample, const Frame& badPose, double badDt, const char* expectText) {
    auto clean = LmaFeatureExtractor::create(0.9);
    auto dirty = LmaFeatureExtractor::create(0.9);
    REQUIRE((clean.ok() && dirty.ok()));
    std::vector<LmaKeyframe> a, b;
    for (int i = 0; i < static_cast<int>(clip.size()); ++i) {
      if (i == atSample) {
        const auto samplesBefore = dirty->sampleCount();
        const double timeBefore = dirty->time();
        auto r = dirty->push(badPose, badDt);
        REQUIRE(!r.ok());
        CHECK(r.error().code == eemc::ErrorCode::kInvalidArgument);
        CHECK(r.error().message.find(expectText) != std::string::npos);
        CHECK(r.error().message.find('\n') == std::string::npos);
        CHECK(dirty->sampleCount() == samplesBefore);
        CHECK(dirty->time() == timeBefore);
      }
      auto ra = clean->push(clip[i], dt);
      auto rb = dirty->push(clip[i], dt);
      REQUIRE((ra.ok() && rb.ok()));
      if (*ra) a.push_back(clean->keyframe());
      if (*rb) b.push_back(dirty->keyframe());
    }
    REQUIRE(a.size() == b.size());
    REQUIRE(!a.empty());
    for (std::size_t k = 0; k < a.size(); ++k) {
      CHECK(a[k].features == b[k].features);
      CHECK(a[k].tEnd == b[k].tEnd);
    }
  };

  SECTION("non-finite positions, at the first sample and mid-window") {
    for (int atSample : {0, 3, 5, 17}) {
      for (double value : {nan, inf, -inf}) {
        for (Role r : {Role::kPelvis, Role::kLeftHip, Role::kRightWrist, Role::kNeck}) {
          Frame bad = clip[static_cast<std::size_t>(atSample)];
          at(bad, r).y = value;
          checkRejected(atSample, bad, dt, std::string(eemc::roleName(r)).c_str());
        }
      }
    }
  }
  SECTION("bad dt") {
    for (double badDt : {0.0, -0.01, nan, inf, -inf, 0.2, 1.0}) checkRejected(7, clip[7], badDt, "dt");
  }
}

TEST_CASE("LMA: extractor matches the naive oracle", "[lma][oracle]") {
  const double L = lma_test::standingBodyScale();
  for (double dt : {1.0 / 30.0, 0.0333333, 1.0 / 60.0, 0.02}) {
    const std::size_t n = static_cast<std::size_t>(12.0 / dt);
    std::vector<Frame> frames;
    for (std::size_t i = 0; i < n; ++i) frames.push_back(lma_test::transformed(lma_test::gait(i * dt), 0.9, Vec3(1, 0, 2), 1.0));
    const auto keys = runUniform(frames, dt, L);
    const auto ref = lma_ref::windows(frames, lma_ref::uniformTimes(n, dt), L);
    INFO("dt " << dt);
    REQUIRE(keys.size() == ref.size());
    REQUIRE(keys.size() > 60);
    double worst = 0.0;
    for (std::size_t k = 0; k < keys.size(); ++k) {
      REQUIRE(keys[k].tStart == Approx(ref[k].tStart).margin(1e-12));
      REQUIRE(keys[k].tEnd == Approx(ref[k].tEnd).margin(1e-12));
      for (std::size_t i = 0; i < 25; ++i) {
        INFO("keyframe " << k << " feature " << eemc::kLmaFeatureNames[i]);
        CHECK(closeRel(keys[k].features[i], ref[k].f[i], 1e-6, 1e-7));
        worst = std::max(worst, std::abs(keys[k].features[i] - ref[k].f[i]) / std::max(std::abs(ref[k].f[i]), 1e-7));
      }
    }
    WARN("oracle max relative deviation at dt " << dt << ": " << worst);
  }
}

TEST_CASE("LMA: features are invariant to yaw, translation and uniform scale", "[lma][invariance]") {
  const double dt = 1.0 / 30.0, L = lma_test::standingBodyScale();
  const auto base = lma_test::gaitClip(300, dt);
  const auto ref = runUniform(base, dt, L);
  REQUIRE(ref.size() == 59);
  auto variant = [&](double yaw, Vec3 offset, double scale) {
    std::vector<Frame> frames;
    for (const auto& f : base) frames.push_back(lma_test::transformed(f, yaw, offset, scale));
    return runUniform(frames, dt, L * scale);
  };
  double worst = 0.0;
  for (double yaw : {0.1, 0.5, 1.0, eemc::kPi / 2, 2.5, eemc::kPi, -0.7, -2.9})
    worst = std::max(worst, maxRelDiff(ref, variant(yaw, Vec3(0.0), 1.0)));
  for (Vec3 off : {Vec3(10, 0, 0), Vec3(-35.5, 2.0, 120.25), Vec3(0, -1, 0)}) worst = std::max(worst, maxRelDiff(ref, variant(0.0, off, 1.0)));
  for (double s : {2.0, 0.5, 100.0, 0.01}) worst = std::max(worst, maxRelDiff(ref, variant(0.0, Vec3(0.0), s)));
  worst = std::max(worst, maxRelDiff(ref, variant(1.3, Vec3(4, 0, -7), 2.0)));
  WARN("synthetic invariance max relative deviation: " << worst);
  CHECK(worst <= 1e-6);
}

TEST_CASE("LMA: push does not allocate", "[lma][alloc]") {
  const double dt = 1.0 / 30.0;
  const auto clip = lma_test::gaitClip(600, dt);
  auto ex = LmaFeatureExtractor::create(0.9);
  REQUIRE(ex.ok());
  REQUIRE(ex->push(clip[0], dt).ok());
  int keys = 0;
  const auto before = eemc_test::allocationCount();
  for (std::size_t i = 1; i < clip.size(); ++i) {
    auto r = ex->push(clip[i], dt);
    keys += r.ok() && *r;
  }
  const auto after = eemc_test::allocationCount();
  CHECK(keys == 119);
  if (eemc_test::allocationCountingAvailable())
    CHECK(after - before == 0);
  else
    WARN("allocation counting is unavailable in sanitizer builds");
}

TEST_CASE("LMA: the two spine lengths are read at the reference rig's rest proportions", "[lma][invariance]") {
  const Frame p = lma_test::standingPose();
  const double L = lma_test::standingBodyScale();
  const auto q = lma_ref::sampleValues(p);
  auto featuresWith = [&](const eemc::LmaRestSpine& spine) {
    auto e = LmaFeatureExtractor::create(L, spine);
    REQUIRE(e.ok());
    for (int f = 0; f < 10; ++f) REQUIRE(e->push(p, f == 0 ? 0.0 : 1.0 / 30.0).ok());
    return e->keyframe().features;
  };
  // The reference rig, and one within the snap, read as they are.
  const eemc::LmaFeatureVector reference = featuresWith(eemc::kReferenceRestSpine);
  CHECK(closeRel(reference[8], q[8] / L, 1e-6));
  const eemc::LmaFeatureVector near = featuresWith({eemc::kReferenceRestSpine.chestPelvis * 1.001, eemc::kReferenceRestSpine.neckChest * 0.999});
  CHECK(near == reference);
  // A rig whose back is 10 % longer and neck 5 % shorter at rest: its spine read as the reference's.
  const eemc::LmaFeatureVector longBack = featuresWith({eemc::kReferenceRestSpine.chestPelvis * 1.1, eemc::kReferenceRestSpine.neckChest * 0.95});
  CHECK(closeRel(longBack[8], reference[8] / 1.1, 1e-6));
  CHECK(closeRel(longBack[9], reference[9] / 0.95, 1e-6));
  for (std::size_t i = 0; i < eemc::kLmaFeatureCount; ++i)
    if (i != 8 && i != 9) CHECK(longBack[i] == reference[i]);
  // reset() keeps the rig's proportions; bad ones are refused and change nothing.
  auto e = LmaFeatureExtractor::create(L, {0.4, 0.2}).value();
  const auto factor = e.spineFactor();
  CHECK(factor[0] == Approx(eemc::kReferenceRestSpine.chestPelvis / 0.4));
  REQUIRE(e.reset(L).ok());
  CHECK(e.spineFactor() == factor);
  for (const eemc::LmaRestSpine bad : {eemc::LmaRestSpine{0.0, 0.2}, eemc::LmaRestSpine{0.3, -1.0}, eemc::LmaRestSpine{std::nan(""), 0.2}}) {
    const eemc::Status s = e.setRestSpine(bad);
    REQUIRE_FALSE(s.ok());
    CHECK_THAT(s.error().message, Catch::Contains("rest spine lengths must be finite and > 0"));
    CHECK(e.spineFactor() == factor);
  }
  CHECK_FALSE(LmaFeatureExtractor::create(L, {0.0, 0.0}).ok());
}
