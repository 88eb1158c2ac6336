#pragma once
// Keeps planted feet planted under the g5 stance rule. g5 moves each ankle along the horizontal line
// between the ankles, which turns as the legs pass each other, so a per-frame offset drags a planted
// foot over the ground (foot skating rose 50-60 % on Sad and Afraid edits). This filter latches each
// ankle's world offset while the baseline foot is in contact (slow horizontally) and eases it toward
// the rule's offset while the foot swings, so the stance changes where feet land, never where they stand.
// The easing is critically damped (two first-order lags in cascade), so the offset leaves a planted
// foot with no jump in velocity: the foot lifts off smoothly instead of snapping toward its new place.
#include <array>
#include <cmath>

#include <eemc/core/math.hpp>

namespace eemc {

class FootPlantFilter {
 public:
  // Contact: the baseline ankle's horizontal speed falls below kEnterSpeed·s m/s; it ends above
  // kLeaveSpeed·s (hysteresis, so a rolling foot does not flicker). s = L / 0.8314. A swinging ankle
  // moves at 2-4 m/s; a rolling stance ankle reaches about 0.6, which lower thresholds (0.4/0.6)
  // mistook for swing (skating +14-18 % on dataset-1_walk_normal_002).
  static constexpr double kEnterSpeed = 0.7, kLeaveSpeed = 1.0;
  // A foot within this height (times s, metres) of the lowest its ankle has been, and slower than
  // kLandingSpeed·s m/s, counts as on the ground: at heel strike and toe-off the capture's ankle still
  // moves at 1-1.5 m/s while the foot touches down, and an offset still easing there would slide the
  // planted foot. (A swinging foot may skim as low at 3 m/s just before it lands: not contact yet.)
  static constexpr double kGroundBand = 0.015;
  static constexpr double kLandingSpeed = 1.6;
  // The lowest height forgets at this rate (times s, m/s), so a walk up a slope keeps finding its ground.
  static constexpr double kGroundRise = 0.02;
  // While swinging, the offset follows the rule's through two lags of this time constant each: 91 % of a
  // change after 0.2 s, 99.7 % after a 0.4 s swing.
  static constexpr double kSwingTimeConstant = 0.05;

  // `baselineAnkle`: the unedited ankle (world); `ruleOffset`: what g5 asks this frame (world,
  // horizontal). Returns the offset to apply. dt == 0 restarts the foot's state.
  Vec3 filter(int side, const Vec3& baselineAnkle, const Vec3& ruleOffset, double dt, double s) {
    Foot& f = feet_[static_cast<std::size_t>(side)];
    if (!f.initialised || !(dt > 0.0)) {
      f = Foot{true, false, baselineAnkle, ruleOffset, ruleOffset, baselineAnkle.y};
      return f.offset;
    }
    const double speed = std::hypot(baselineAnkle.x - f.last.x, baselineAnkle.z - f.last.z) / dt;
    f.last = baselineAnkle;
    f.lowest = std::min(f.lowest + kGroundRise * s * dt, baselineAnkle.y);
    f.slow = f.slow ? speed < kLeaveSpeed * s : speed < kEnterSpeed * s;
    f.planted = f.slow || (baselineAnkle.y < f.lowest + kGroundBand * s && speed < kLandingSpeed * s);
    if (f.planted) {
      f.easing = f.offset;  // held: the next swing starts at rest
    } else {
      const double k = 1.0 - std::exp(-dt / kSwingTimeConstant);
      f.easing += k * (ruleOffset - f.easing);
      f.offset += k * (f.easing - f.offset);
    }
    return f.offset;
  }
  // Back to no offset (no edit is shown); the next filter() call starts afresh.
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    for (auto& f : s.feet_) a(f.initialised, f.planted, f.last, f.offset, f.easing, f.lowest, f.slow);
  }
  void reset() { feet_ = {}; }
  bool planted(int side) const { return feet_[static_cast<std::size_t>(side)].planted; }

 private:
  struct Foot {
    bool initialised = false;
    bool planted = false;
    Vec3 last{0.0};
    Vec3 offset{0.0};
    Vec3 easing{0.0};     // the first lag's state
    double lowest = 0.0;  // the ankle's lowest height lately
    bool slow = false;    // the speed test alone (with its hysteresis)
  };
  std::array<Foot, 2> feet_{};
};

}  // namespace eemc
