#pragma once
// Streaming LMA feature extractor, feature set lma-v1 (docs/method.md, LMA features).
//
// Feed it one sample of the 15 role positions at a time (canonical frame: Y up, metres) together
// with the time step since the previous sample. Every 1/6 s of motion time it completes a window
// and produces an LmaKeyframe: the 25 features of kLmaFeatureNames plus the window's start and end
// time. State is a fixed set of accumulators: push() never allocates.
//
// Time convention
//   * The first push after construction or reset() is the sample at t = 0; its dt is ignored.
//   * Every later push is at t = t_prev + dt; dt must be finite, ≥ kLmaMinStep (10 µs: below it
//     velocities and jerks lose all meaning and can overflow) and ≤ kLmaMaxStep (1/6 s, one keyframe
//     interval: a longer step means the caller lost frames, and a window would hold no motion
//     detail). Positions must be finite and within kLmaMaxRoleDistance body scales of the origin.
//     Anything else is an kInvalidArgument error, so every feature of every keyframe is finite.
//   * Boundaries are b_w = w/6 s, w = 1, 2, ... (computed from w, never accumulated, so they do not
//     drift). Window w closes at the first sample with t ≥ b_w − dt/2 (the sample nearest to b_w,
//     dt being that sample's own step). If that sample also satisfies later boundaries (possible
//     only with very irregular steps), those boundaries are skipped: a window always ends on a
//     sample that lies after its start.
//   * The closing sample is the end sample of window w and the start sample of window w+1. Means and
//     maxima run over the samples in (t_start, t_end]; the first window also includes the sample at
//     t = 0. Speeds use the start and end samples and the real elapsed time t_end − t_start.
//   * An incomplete trailing window produces nothing.
//
// Validation: a non-finite position or a bad dt returns an error and leaves the extractor exactly as
// it was, so the caller can drop the sample and continue.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include <eemc/core/heading_frame.hpp>
#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/lma_feature_set.hpp>
#include <eemc/core/math.hpp>
#include <eemc/core/result.hpp>

namespace eemc {

inline constexpr double kLmaKeyframeInterval = 1.0 / 6.0;    // seconds of motion time per window
inline constexpr double kLmaMaxStep = kLmaKeyframeInterval;  // largest accepted dt
inline constexpr double kLmaMinStep = 1e-5;                  // smallest accepted dt
inline constexpr double kLmaMaxRoleDistance = 1e6;           // body scales from the origin

// One completed window.
struct LmaKeyframe {
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.tStart, s.tEnd, s.boundary, s.sampleCount, s.features);
  }
  double tStart = 0.0;          // time of the start sample (s, since the first push)
  double tEnd = 0.0;            // time of the end sample
  std::int64_t boundary = 0;    // w: the window closed at the sample nearest to w/6 s
  int sampleCount = 0;          // samples aggregated by the means and maxima
  LmaFeatureVector features{};  // kLmaFeatureNames order, normalised by the body scale
};

// A rig's spine at rest, in body scales: pelvis to chest role and chest to neck. Nobody's spine
// stretches as they walk, so these two features say mostly what the rig's proportions are; read as
// they are, a rig a few per cent longer in the back than the models' reads as another emotion. The
// extractor rescales them by the reference rig's rest spine over this rig's own.
struct LmaRestSpine {
  double chestPelvis = 0.0;
  double neckChest = 0.0;
};
// The Bandai-Namco rigs' (every skeleton of both datasets): the models learned from them.
inline constexpr LmaRestSpine kReferenceRestSpine{0.30878812, 0.20454619};
// A rig within this fraction of the reference is read as it is (the datasets' skeletons differ in
// the last digits of their offsets).
inline constexpr double kRestSpineSnap = 2e-3;

inline LmaRestSpine restSpineFromRest(const PerRole<Vec3>& rest) {
  const double L = bodyScaleFromRest(rest);
  return {glm::length(rest[index(Role::kChest)] - rest[index(Role::kPelvis)]) / L,
          glm::length(rest[index(Role::kNeck)] - rest[index(Role::kChest)]) / L};
}

namespace lma_detail {

// Feature indices, named once so the formulas below read like the table of docs/method.md.
enum : std::size_t {
  kMaxHandDistance = 0,
  kLHandHip,
  kRHandHip,
  kMaxStride,
  kLHandChest,
  kRHandChest,
  kLElbowHip,
  kRElbowHip,
  kChestPelvis,
  kNeckChest,
  kTotalVolume,
  kLowerVolume,
  kUpperVolume,
  kAreaHandsNeck,
  kAreaFeetHip,
  kPerSampleCount,        // 0..14 are aggregated over the samples of a window
  kSpeedBase = 15,        // 15..19
  kAccelerationBase = 20  // 20..24
};

// Roles whose displacement gives features 15-19 (and 20-24), in feature order.
inline constexpr std::array<Role, 5> kTrackedRoles = {Role::kLeftWrist, Role::kRightWrist, Role::kLeftAnkle, Role::kRightAnkle, Role::kNeck};

inline constexpr std::array<Role, 7> kLowerBodyRoles = {Role::kPelvis,    Role::kLeftHip,   Role::kRightHip,  Role::kLeftKnee,
                                                        Role::kRightKnee, Role::kLeftAnkle, Role::kRightAnkle};
inline constexpr std::array<Role, 9> kUpperBodyRoles = {Role::kPelvis,       Role::kChest,         Role::kNeck,
                                                        Role::kLeftShoulder, Role::kRightShoulder, Role::kLeftElbow,
                                                        Role::kRightElbow,   Role::kLeftWrist,     Role::kRightWrist};

inline double distance(const PerRole<Vec3>& p, Role a, Role b) { return glm::length(p[index(a)] - p[index(b)]); }

inline double triangleArea(const Vec3& a, const Vec3& b, const Vec3& c) { return 0.5 * glm::length(glm::cross(b - a, c - a)); }

template <std::size_t N>
double aabbVolume(const PerRole<Vec3>& local, const std::array<Role, N>& roles) {
  Vec3 lo = local[index(roles[0])], hi = lo;
  for (Role r : roles) {
    lo = glm::min(lo, local[index(r)]);
    hi = glm::max(hi, local[index(r)]);
  }
  const Vec3 e = hi - lo;
  return e.x * e.y * e.z;
}

// Features 0-14 of one sample, already normalised (lengths / L, areas / L², volumes / L³; the two
// spine lengths also by `spineFactor`, the reference rest spine over the rig's).
// Distances and areas are invariant under the rigid heading-frame transform, so they are taken
// directly from world positions; only the axis-aligned boxes need the heading frame.
inline void perSampleQuantities(const PerRole<Vec3>& p, const HeadingFrame& heading, double invL, const std::array<double, 2>& spineFactor,
                                std::array<double, kPerSampleCount>& q) {
  q[kMaxHandDistance] = distance(p, Role::kLeftWrist, Role::kRightWrist);
  q[kLHandHip] = distance(p, Role::kLeftWrist, Role::kPelvis);
  q[kRHandHip] = distance(p, Role::kRightWrist, Role::kPelvis);
  q[kMaxStride] = distance(p, Role::kLeftAnkle, Role::kRightAnkle);
  q[kLHandChest] = distance(p, Role::kLeftWrist, Role::kChest);
  q[kRHandChest] = distance(p, Role::kRightWrist, Role::kChest);
  q[kLElbowHip] = distance(p, Role::kLeftElbow, Role::kPelvis);
  q[kRElbowHip] = distance(p, Role::kRightElbow, Role::kPelvis);
  q[kChestPelvis] = distance(p, Role::kChest, Role::kPelvis);
  q[kNeckChest] = distance(p, Role::kNeck, Role::kChest);
  for (std::size_t i = 0; i <= kNeckChest; ++i) q[i] *= invL;
  q[kChestPelvis] *= spineFactor[0];
  q[kNeckChest] *= spineFactor[1];

  PerRole<Vec3> local;
  for (std::size_t r = 0; r < kRoleCount; ++r) local[r] = heading.toLocal(p[r]);
  const double invL3 = invL * invL * invL;
  Vec3 lo = local[0], hi = local[0];
  for (const Vec3& v : local) {
    lo = glm::min(lo, v);
    hi = glm::max(hi, v);
  }
  const Vec3 e = hi - lo;
  q[kTotalVolume] = e.x * e.y * e.z * invL3;
  q[kLowerVolume] = aabbVolume(local, kLowerBodyRoles) * invL3;
  q[kUpperVolume] = aabbVolume(local, kUpperBodyRoles) * invL3;

  const double invL2 = invL * invL;
  q[kAreaHandsNeck] = triangleArea(p[index(Role::kLeftWrist)], p[index(Role::kRightWrist)], p[index(Role::kNeck)]) * invL2;
  q[kAreaFeetHip] = triangleArea(p[index(Role::kLeftAnkle)], p[index(Role::kRightAnkle)], p[index(Role::kPelvis)]) * invL2;
}

inline bool isMaxFeature(std::size_t i) { return i == kMaxHandDistance || i == kMaxStride; }

}  // namespace lma_detail

class LmaFeatureExtractor {
 public:
  // Uses the reference body scale; call reset(L) for any other skeleton.
  LmaFeatureExtractor() { resetState(kReferenceBodyScale); }

  static Result<LmaFeatureExtractor> create(double bodyScale, const LmaRestSpine& restSpine = kReferenceRestSpine) {
    LmaFeatureExtractor e;
    if (Status s = e.reset(bodyScale); !s) return s.error();
    if (Status s = e.setRestSpine(restSpine); !s) return s.error();
    return e;
  }

  // The rig's rest spine (restSpineFromRest of its rest pose); kept across reset(). Fails (state
  // unchanged) unless both lengths are finite and > 0.
  Status setRestSpine(const LmaRestSpine& spine) {
    if (!(std::isfinite(spine.chestPelvis) && spine.chestPelvis > 0.0 && std::isfinite(spine.neckChest) && spine.neckChest > 0.0))
      return makeError(ErrorCode::kInvalidArgument, "LMA extractor: the rest spine lengths must be finite and > 0, got " +
                                                        std::to_string(spine.chestPelvis) + " and " + std::to_string(spine.neckChest) +
                                                        " body scales (pelvis to chest, chest to neck)");
    auto factor = [](double reference, double rig) {
      const double f = reference / rig;
      return std::abs(f - 1.0) <= kRestSpineSnap ? 1.0 : f;
    };
    spineFactor_ = {factor(kReferenceRestSpine.chestPelvis, spine.chestPelvis), factor(kReferenceRestSpine.neckChest, spine.neckChest)};
    return {};
  }
  // The factors the two spine features are read with (1 for a rig of the reference's proportions).
  const std::array<double, 2>& spineFactor() const { return spineFactor_; }

  // Forgets all samples; the next push is t = 0. Fails (state unchanged) unless L is finite and > 0.
  Status reset(double bodyScale) {
    if (!std::isfinite(bodyScale) || !(bodyScale > 0.0))
      return makeError(ErrorCode::kInvalidArgument, "LMA extractor: body scale must be finite and > 0, got " + std::to_string(bodyScale));
    resetState(bodyScale);
    return {};
  }
  // Same body scale, fresh stream.
  void reset() { resetState(bodyScale_); }

  // Adds one sample. Returns true when the sample closed a window; keyframe() then holds it.
  Result<bool> push(const PerRole<Vec3>& positions, double dt) {
    for (std::size_t r = 0; r < kRoleCount; ++r) {
      if (!isFinite(positions[r]))
        return makeError(ErrorCode::kInvalidArgument, "LMA extractor: role " + std::string(kRoleNames[r]) + " position is not finite");
      const Vec3& p = positions[r];
      if (!(std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) * invL_ <= kLmaMaxRoleDistance))
        return makeError(ErrorCode::kInvalidArgument,
                         "LMA extractor: role " + std::string(kRoleNames[r]) + " position is more than 1e6 body scales from the origin");
    }
    const bool first = sampleCount_ == 0;
    if (!first && !(dt >= kLmaMinStep && dt <= kLmaMaxStep))  // also rejects NaN
      return makeError(ErrorCode::kInvalidArgument, "LMA extractor: dt must be in [1e-5, 1/6] s, got " + std::to_string(dt));
    // From here on nothing can fail, so the state changes only for accepted samples.

    HeadingFrame heading;
    computeHeadingFrame(positions[index(Role::kPelvis)], positions[index(Role::kLeftHip)], positions[index(Role::kRightHip)], heading, &heading_);
    heading_ = heading;
    std::array<double, lma_detail::kPerSampleCount> q;
    lma_detail::perSampleQuantities(positions, heading, invL_, spineFactor_, q);

    if (first) {
      time_ = 0.0;
      sampleCount_ = 1;
      startTime_ = 0.0;
      for (std::size_t k = 0; k < lma_detail::kTrackedRoles.size(); ++k) start_[k] = positions[index(lma_detail::kTrackedRoles[k])];
      accumulate(q);
      return false;
    }

    time_ += dt;
    ++sampleCount_;
    accumulate(q);
    if (!(time_ >= boundaryTime(nextBoundary_) - 0.5 * dt)) return false;

    closeWindow(positions);
    ++nextBoundary_;
    while (time_ >= boundaryTime(nextBoundary_) - 0.5 * dt) ++nextBoundary_;  // see "skipped" above
    return true;
  }

  // The most recently completed window (valid after a push returned true).
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    // The body scale and rest spine are the configuration's.
    a(s.time_, s.sampleCount_, s.nextBoundary_, s.keyframeCount_, s.heading_, s.startTime_);
    a.bounded(s.windowSamples_, 0, std::numeric_limits<int>::max(), "the feature window's sample count is out of range");
    a(s.aggregate_, s.start_, s.velocity_, s.keyframe_);
  }
  const LmaKeyframe& keyframe() const { return keyframe_; }
  std::int64_t keyframeCount() const { return keyframeCount_; }
  double bodyScale() const { return bodyScale_; }
  double time() const { return time_; }  // time of the last accepted sample
  std::int64_t sampleCount() const { return sampleCount_; }

 private:
  static double boundaryTime(std::int64_t w) { return static_cast<double>(w) / 6.0; }

  void resetState(double bodyScale) {
    bodyScale_ = bodyScale;
    invL_ = 1.0 / bodyScale;
    time_ = 0.0;
    sampleCount_ = 0;
    nextBoundary_ = 1;
    keyframeCount_ = 0;
    keyframe_ = LmaKeyframe{};
    heading_ = HeadingFrame{};
    clearWindow();
    velocity_.fill(Vec3(0.0));  // v_prev of the first window
  }

  void clearWindow() {
    windowSamples_ = 0;
    aggregate_.fill(0.0);
  }

  void accumulate(const std::array<double, lma_detail::kPerSampleCount>& q) {
    for (std::size_t i = 0; i < q.size(); ++i) {
      if (lma_detail::isMaxFeature(i))
        aggregate_[i] = windowSamples_ == 0 ? q[i] : std::max(aggregate_[i], q[i]);
      else
        aggregate_[i] += q[i];
    }
    ++windowSamples_;
  }

  void closeWindow(const PerRole<Vec3>& endPositions) {
    using namespace lma_detail;
    LmaKeyframe& k = keyframe_;
    k.tStart = startTime_;
    k.tEnd = time_;
    k.boundary = nextBoundary_;
    k.sampleCount = windowSamples_;
    const double invN = 1.0 / windowSamples_;
    for (std::size_t i = 0; i < kPerSampleCount; ++i) k.features[i] = static_cast<float>(isMaxFeature(i) ? aggregate_[i] : aggregate_[i] * invN);
    const double invDuration = 1.0 / (time_ - startTime_);
    for (std::size_t j = 0; j < kTrackedRoles.size(); ++j) {
      const Vec3 end = endPositions[index(kTrackedRoles[j])];
      const Vec3 v = (end - start_[j]) * (invL_ * invDuration);  // body lengths per second
      k.features[kSpeedBase + j] = static_cast<float>(glm::length(v));
      k.features[kAccelerationBase + j] = static_cast<float>(glm::length(v - velocity_[j]) * invDuration);
      velocity_[j] = v;
      start_[j] = end;
    }
    startTime_ = time_;
    ++keyframeCount_;
    clearWindow();
  }

  double bodyScale_ = kReferenceBodyScale;
  double invL_ = 1.0 / kReferenceBodyScale;
  std::array<double, 2> spineFactor_{1.0, 1.0};
  double time_ = 0.0;
  std::int64_t sampleCount_ = 0;
  std::int64_t nextBoundary_ = 1;
  std::int64_t keyframeCount_ = 0;
  HeadingFrame heading_;  // last sample's frame: fallback when the hips are vertically aligned

  // Current window.
  double startTime_ = 0.0;
  int windowSamples_ = 0;
  std::array<double, lma_detail::kPerSampleCount> aggregate_{};  // sums (means) or maxima
  std::array<Vec3, 5> start_{};                                  // tracked roles at the start sample
  std::array<Vec3, 5> velocity_{};                               // v of the previous window, normalised

  LmaKeyframe keyframe_;
};

// Batch form: all keyframes of a uniformly sampled sequence. Errors name the offending frame.
inline Result<std::vector<LmaKeyframe>> extractLmaFeatures(std::span<const PerRole<Vec3>> frames, double frameTime, double bodyScale,
                                                           const LmaRestSpine& restSpine = kReferenceRestSpine) {
  auto extractor = LmaFeatureExtractor::create(bodyScale, restSpine);
  if (!extractor) return extractor.error();
  std::vector<LmaKeyframe> out;
  if (frameTime > 0.0 && frameTime <= kLmaMaxStep)  // a bad frameTime fails at frame 1 below
    out.reserve(static_cast<std::size_t>(static_cast<double>(frames.size()) * frameTime * 6.0) + 1);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    auto r = extractor->push(frames[f], frameTime);
    if (!r) return makeError(r.error().code, "frame " + std::to_string(f) + ": " + r.error().message);
    if (r.value()) out.push_back(extractor->keyframe());
  }
  if (out.empty())
    return makeError(ErrorCode::kInvalidArgument, "the clip (" + std::to_string(frames.size()) + " frames, " +
                                                      std::to_string(frames.empty() ? 0.0 : static_cast<double>(frames.size() - 1) * frameTime) +
                                                      " s) is shorter than one feature window (1/6 s)");
  return out;
}

}  // namespace eemc
