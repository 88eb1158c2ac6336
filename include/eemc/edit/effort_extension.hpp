#pragma once
// The "effort" extension: the six rules change posture only, while arousal lives mostly in
// the speed and acceleration features (15-24). Effort scales the oscillation of the arms and the neck
// about their running means (in the heading frame), and the pelvis bob about its running height, by
// one coefficient e: e > 1 swings and bounces more, e < 1 less. The horizontal root path and the
// feet are untouched (scaling foot oscillation would make planted feet slide), so features 17, 18,
// 22 and 23 are left alone. e is fitted by Powell from e = 1 with 1/sigma^2 weighting, against a
// per-keyframe model that reproduces the extractor's speed and acceleration features for any e
// exactly (up to what IK cannot reach). Unlike the rule coefficients' objective, the *mean* over the
// recorded windows is matched to the target: accelerations vary a lot from window to window, and
// the rule coefficients' per-window squared error then prefers shrinking every window (it fitted e = 0.08
// for a target that e = 0.6 reproduces exactly; see tests/edit/test_effort_extension.cpp). Only the accelerations
// enter the fit: a window's speed is mostly the walking speed, which effort cannot change (the root
// path is kept), so fitting speeds drove e to its bounds (measured in docs/evaluation.md's notes).
#include <array>
#include <cmath>
#include <span>

#include <glm/geometric.hpp>

#include <eemc/core/heading_frame.hpp>
#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/lma_feature_set.hpp>
#include <eemc/core/math.hpp>

namespace eemc {

// Roles whose heading-frame oscillation effort scales; the elbows follow the wrists so the arm
// swings as one piece.
inline constexpr std::array<Role, 5> kEffortRoles = {Role::kLeftWrist, Role::kRightWrist, Role::kLeftElbow, Role::kRightElbow, Role::kNeck};
// Effort-driven features: wrist and neck speeds and accelerations; the fit uses the accelerations, from
// kEffortFittedFrom on.
inline constexpr std::array<int, 6> kEffortFeatures = {
    featureIndex(LmaFeature::kLeftHandSpeed),        featureIndex(LmaFeature::kRightHandSpeed),        featureIndex(LmaFeature::kNeckSpeed),
    featureIndex(LmaFeature::kLeftHandAcceleration), featureIndex(LmaFeature::kRightHandAcceleration), featureIndex(LmaFeature::kNeckAcceleration)};
inline constexpr std::size_t kEffortFittedFrom = 3;
// The fitted coefficient is kept in this range: above 1.5 swinging wrists leave the arm's reach
// (IK residuals up to 0.5 m at 2.5), below 0.25 the arms freeze.
inline constexpr double kEffortMin = 0.25, kEffortMax = 1.5;

// Running means of the effort roles (heading frame) and of the pelvis height (world), each through two
// cascaded exponential filters (time constant 0.5 s each): a 1 Hz gait oscillation leaks into the mean
// at about 9 %, while slow posture changes are followed within a second or two.
class EffortTracker {
 public:
  static constexpr double kTimeConstant = 0.5;

  // `local` are the baseline's heading-frame role positions; `pelvisHeight` the pelvis' world height.
  // The first sample (dt == 0 or never initialised) starts the means at the sample itself.
  void update(const PerRole<Vec3>& local, double pelvisHeight, double dt) {
    if (!initialised_ || !(dt > 0.0)) {
      if (!initialised_) {
        for (std::size_t i = 0; i < kEffortRoles.size(); ++i) mean1_[i] = mean2_[i] = local[index(kEffortRoles[i])];
        height1_ = height2_ = pelvisHeight;
        initialised_ = true;
      }
    } else {
      const double a = 1.0 - std::exp(-dt / kTimeConstant);
      for (std::size_t i = 0; i < kEffortRoles.size(); ++i) {
        mean1_[i] += a * (local[index(kEffortRoles[i])] - mean1_[i]);
        mean2_[i] += a * (mean1_[i] - mean2_[i]);
      }
      height1_ += a * (pelvisHeight - height1_);
      height2_ += a * (height1_ - height2_);
    }
    for (std::size_t i = 0; i < kEffortRoles.size(); ++i) oscillation_[i] = local[index(kEffortRoles[i])] - mean2_[i];
    bob_ = pelvisHeight - height2_;
  }
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.initialised_, s.mean1_, s.mean2_, s.oscillation_, s.height1_, s.height2_, s.bob_);
  }
  void reset() { initialised_ = false; }

  // Heading-frame offset of effort role i from its running mean, and the pelvis' offset in height.
  const Vec3& oscillation(std::size_t i) const { return oscillation_[i]; }
  double bob() const { return bob_; }
  // How far a world position of effort role i moves per unit of (e - 1): the pelvis bob carries
  // the whole upper body, the role's own oscillation is added in the heading frame.
  Vec3 worldShiftPerUnit(std::size_t i, const HeadingFrame& heading) const {
    return heading.directionToWorld(oscillation_[i]) + Vec3(0.0, bob_, 0.0);
  }

 private:
  bool initialised_ = false;
  std::array<Vec3, kEffortRoles.size()> mean1_{}, mean2_{}, oscillation_{};
  double height1_ = 0.0, height2_ = 0.0, bob_ = 0.0;
};

// One baseline keyframe as the effort fit sees it, for the tracked effectors l_wrist, r_wrist, neck
// (extractor slots 0, 1, 4): the window velocity v (body lengths per second, as the extractor computes
// it) and its change per unit of (e - 1), for this window and the previous one, and 1 / duration.
struct EffortWindow {
  static constexpr std::array<int, 3> kTrackedSlots = {0, 1, 4};  // l_hand, r_hand, neck
  std::array<Vec3, 3> v{}, u{}, vPrev{}, uPrev{};
  double invDuration = 0.0;
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.v, s.u, s.vPrev, s.uPrev, s.invDuration);
  }
};

// Builds EffortWindow rows from the stream: call start() on the stream's first sample and close() on
// each sample that closed a keyframe, with world positions and per-unit shifts of the effectors.
class EffortWindowRecorder {
 public:
  void start(const std::array<Vec3, 3>& positions, const std::array<Vec3, 3>& shifts) {
    startPos_ = positions;
    startShift_ = shifts;
    vPrev_.fill(Vec3(0.0));
    uPrev_.fill(Vec3(0.0));
  }
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.startPos_, s.startShift_, s.vPrev_, s.uPrev_);
  }
  EffortWindow close(const std::array<Vec3, 3>& positions, const std::array<Vec3, 3>& shifts, double duration, double bodyScale) {
    EffortWindow w;
    w.invDuration = 1.0 / duration;
    const double k = w.invDuration / bodyScale;
    for (std::size_t i = 0; i < 3; ++i) {
      w.v[i] = (positions[i] - startPos_[i]) * k;
      w.u[i] = (shifts[i] - startShift_[i]) * k;
      w.vPrev[i] = vPrev_[i];
      w.uPrev[i] = uPrev_[i];
      vPrev_[i] = w.v[i];
      uPrev_[i] = w.u[i];
    }
    startPos_ = positions;
    startShift_ = shifts;
    return w;
  }

 private:
  std::array<Vec3, 3> startPos_{}, startShift_{}, vPrev_{}, uPrev_{};
};

// Speed and acceleration features of one window under effort e, in kEffortFeatures order.
inline std::array<double, 6> effortFeatures(double e, const EffortWindow& w) {
  std::array<double, 6> f{};
  const double d = e - 1.0;
  for (std::size_t i = 0; i < 3; ++i) {
    const Vec3 v = w.v[i] + d * w.u[i];
    const Vec3 vp = w.vPrev[i] + d * w.uPrev[i];
    f[i] = glm::length(v);
    f[3 + i] = glm::length(v - vp) * w.invDuration;
  }
  return f;
}

// E(e) = sum over the fitted effort features of ((target_j - mean_w f_wj(e)) / sigma_j)^2.
inline double effortError(double e, std::span<const EffortWindow> windows, const LmaFeatureVector& target,
                          const std::array<double, kLmaFeatureCount>& sigma) {
  if (windows.empty()) return 0.0;
  std::array<double, kEffortFeatures.size()> mean{};
  for (const EffortWindow& w : windows) {
    const auto f = effortFeatures(e, w);
    for (std::size_t k = kEffortFittedFrom; k < kEffortFeatures.size(); ++k) mean[k] += f[k];
  }
  double err = 0.0;
  for (std::size_t k = kEffortFittedFrom; k < kEffortFeatures.size(); ++k) {
    const auto j = static_cast<std::size_t>(kEffortFeatures[k]);
    const double r = (target[j] - mean[k] / static_cast<double>(windows.size())) / sigma[j];
    err += r * r;
  }
  return err;
}

}  // namespace eemc
