#pragma once
// Streaming gait phase: where a walk is in its stride, from the feet alone, in any walking direction.
//
// The horizontal vector from the right ankle to the left one, in the heading frame (so a turning walk
// does not turn it), swings back and forth once per stride along the direction of travel: forward and
// back for a forward or backward walk, side to side for a sideways one. Its running mean is removed and
// its principal axis of variation (a running 2x2 covariance) gives the stepping axis, signed so that it
// points where the pelvis travels (kept while the body stands still). The ankle separation along that
// axis, s, is then close to A cos(2 pi phase): phase 0 when the left foot leads the travel most, 0.5
// when the right one does. A phase-locked loop follows atan2(-s'/w, s): it advances at the stride rate
// w between samples and is pulled toward the measurement, so the phase is smooth and never runs
// backwards, and the stride rate adapts within a few strides.
//
// One estimator per stream; push() is O(1) and allocates nothing. The same code labels the training
// clips and runs in the controller, so the phase a layer was learned with is the phase it is applied at.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <eemc/core/heading_frame.hpp>
#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/math.hpp>

namespace eemc {

struct GaitPhaseSettings {
  double strideSeconds = 1.1;     // initial stride period (two steps)
  double minStrideSeconds = 0.5;  // the stride rate is kept within these
  double maxStrideSeconds = 2.6;
  double meanSeconds = 1.5;      // time constant of the running mean and covariance
  double velocitySeconds = 0.4;  // time constant of the travel direction
  double lockSeconds = 0.15;     // the loop's pull toward the measured phase
  double minAmplitude = 0.04;    // of L: below, the feet are not stepping (phase coasts)
  double settleStrides = 1.0;    // strides of stepping before the phase counts as settled
};

struct GaitPhase {
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.phase, s.strideSeconds, s.amplitude, s.stepping);
  }
  double phase = 0.0;        // [0, 1): 0 = left foot leading the travel most
  double strideSeconds = 0;  // current stride period estimate
  double amplitude = 0.0;    // stepping amplitude, of L
  bool stepping = false;     // amplitude above the settings' minimum and the estimate settled
};

class GaitPhaseEstimator {
 public:
  explicit GaitPhaseEstimator(double bodyScale, GaitPhaseSettings settings = {}) : L_(bodyScale), s_(settings) { reset(); }

  void reset() {
    started_ = false;
    phase_ = 0.0;
    omega_ = 2.0 * std::numbers::pi / s_.strideSeconds;
    mean_[0] = mean_[1] = 0.0;
    cov_[0] = cov_[1] = cov_[2] = 0.0;
    axis_[0] = 0.0;
    axis_[1] = 1.0;  // forward until told otherwise
    travel_[0] = travel_[1] = 0.0;
    prevS_ = 0.0;
    settled_ = 0.0;
    elapsed_ = 0.0;
    out_ = {};
    out_.strideSeconds = s_.strideSeconds;
  }

  // One sample: canonical role positions (Y up, metres), the heading frame of this pose, and the
  // seconds since the previous sample (0 on the first).
  const GaitPhase& push(const PerRole<Vec3>& roles, const HeadingFrame& heading, double dt) {
    const Vec3 d = roles[index(Role::kLeftAnkle)] - roles[index(Role::kRightAnkle)];
    const double dx = glm::dot(d, heading.right) / L_, dz = glm::dot(d, heading.forward) / L_;
    const Vec3 pelvis = roles[index(Role::kPelvis)];
    if (!started_ || !(dt > 0.0)) {
      started_ = true;
      mean_[0] = dx;
      mean_[1] = dz;
      prevPelvis_ = pelvis;
      prevS_ = 0.0;
      return out_;
    }
    // Until a time constant has passed the mean and covariance are plain averages of what came, so a
    // stream's first stride already has its stepping amplitude instead of one decayed from zero.
    elapsed_ += dt;
    if (dt != decayDt_) {  // games step at a steady dt: the decays are worked out once per change of it
      decayDt_ = dt;
      meanDecay_ = 1.0 - std::exp(-dt / s_.meanSeconds);
      velocityDecay_ = 1.0 - std::exp(-dt / s_.velocitySeconds);
    }
    const double am = std::max(meanDecay_, dt / elapsed_);
    mean_[0] += am * (dx - mean_[0]);
    mean_[1] += am * (dz - mean_[1]);
    const double ex = dx - mean_[0], ez = dz - mean_[1];
    cov_[0] += am * (ex * ex - cov_[0]);
    cov_[1] += am * (ex * ez - cov_[1]);
    cov_[2] += am * (ez * ez - cov_[2]);

    // Travel direction in the heading frame: the pelvis's horizontal velocity, smoothed.
    const Vec3 v = (pelvis - prevPelvis_) / dt;
    prevPelvis_ = pelvis;
    const double av = velocityDecay_;
    travel_[0] += av * (glm::dot(v, heading.right) / L_ - travel_[0]);
    travel_[1] += av * (glm::dot(v, heading.forward) / L_ - travel_[1]);

    // Principal axis of the 2x2 covariance [a b; b c]: at angle theta = atan2(2b, a - c) / 2, so along
    // (r + a - c, 2b) with r = |(a - c, 2b)| (the half-angle identity; no trigonometry per frame).
    const double a = cov_[0], b = cov_[1], c = cov_[2];
    const double r = std::sqrt((a - c) * (a - c) + 4.0 * b * b), hx = r + (a - c), hz = 2.0 * b;  // of order 1: no hypot needed
    const double hn = std::sqrt(hx * hx + hz * hz);
    double ax = 1.0, az = 0.0;  // isotropic: theta = 0
    if (hn > 0.0) {
      ax = hx / hn;
      az = hz / hn;
    } else if (r > 0.0) {  // b = 0, c > a: theta = +-90 degrees
      ax = 0.0;
      az = std::signbit(b) ? -1.0 : 1.0;
    }
    // Sign: along the travel when there is some, else as before (no flip while standing or at the turn
    // of the axis).
    const double along =
        travel_[0] * travel_[0] + travel_[1] * travel_[1] > 0.05 * 0.05 ? ax * travel_[0] + az * travel_[1] : ax * axis_[0] + az * axis_[1];
    if (along < 0.0) {
      ax = -ax;
      az = -az;
    }
    axis_[0] = ax;
    axis_[1] = az;
    const double lambda = 0.5 * (a + c + r);
    const double amplitude = std::sqrt(2.0 * std::max(lambda, 0.0));

    // s and its rate, both at the middle of the last step (a backward difference is centred there),
    // then carried forward by half a step.
    const double s = ex * ax + ez * az;
    const double sdot = (s - prevS_) / dt, sMid = 0.5 * (s + prevS_);
    prevS_ = s;

    // Phase-locked loop.
    phase_ += omega_ * dt;
    const bool stepping = amplitude > s_.minAmplitude;
    if (stepping) {
      const double measured = std::atan2(-sdot / omega_, sMid) + 0.5 * omega_ * dt;
      const double error = wrapAngle(measured - phase_);
      const double k = std::min(1.0, dt / s_.lockSeconds);
      // Pull the phase, never backwards beyond a standstill within one sample.
      phase_ += std::max(k * error, -omega_ * dt);
      const double minW = 2.0 * std::numbers::pi / s_.maxStrideSeconds, maxW = 2.0 * std::numbers::pi / s_.minStrideSeconds;
      const double ki = 0.25 / (s_.lockSeconds * s_.lockSeconds);  // critically damped with the pull above
      omega_ = std::clamp(omega_ + ki * error * dt, minW, maxW);
      settled_ = std::min(1.0, settled_ + dt / (s_.settleStrides * s_.strideSeconds));
    } else {
      settled_ = std::max(0.0, settled_ - dt / s_.strideSeconds);
    }
    phase_ = wrapAngle(phase_);
    out_.phase = phase_ < 0.0 ? phase_ / (2.0 * std::numbers::pi) + 1.0 : phase_ / (2.0 * std::numbers::pi);
    if (out_.phase >= 1.0) out_.phase -= 1.0;
    out_.strideSeconds = 2.0 * std::numbers::pi / omega_;
    out_.amplitude = amplitude;
    out_.stepping = stepping && settled_ >= 1.0;
    return out_;
  }

  const GaitPhase& current() const { return out_; }
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.started_, s.phase_, s.omega_, s.mean_, s.cov_, s.axis_, s.travel_, s.prevPelvis_, s.prevS_, s.settled_, s.elapsed_,
      s.out_);  // L_, s_: configuration
  }

 private:
  static double wrapAngle(double x) {
    const double tau = 2.0 * std::numbers::pi;
    if (x >= -std::numbers::pi && x < std::numbers::pi) return x;  // the usual case: no fmod
    x = std::fmod(x + std::numbers::pi, tau);
    if (x < 0.0) x += tau;
    return x - std::numbers::pi;
  }

  double L_;
  GaitPhaseSettings s_;
  bool started_ = false;
  double phase_ = 0.0, omega_ = 0.0;
  double mean_[2]{}, cov_[3]{}, axis_[2]{}, travel_[2]{};
  Vec3 prevPelvis_{0.0};
  double prevS_ = 0.0, settled_ = 0.0, elapsed_ = 0.0;
  GaitPhase out_;
  // Of the last dt (not state: a function of dt alone; NaN, so the first sample works them out).
  double decayDt_ = std::numeric_limits<double>::quiet_NaN(), meanDecay_ = 0.0, velocityDecay_ = 0.0;
};

}  // namespace eemc
