#pragma once
// Turning per-keyframe PAD predictions into what a game shows (docs/method.md, Classifier): the live estimate (mean
// of the last 10 predictions) and the clip-final estimate. Both are O(1) memory and allocation-free,
// so a character can be classified for hours.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <eemc/core/pad.hpp>

namespace eemc {

// Mean of the most recent `kWindow` predictions (fewer at the start).
class LivePadEstimate {
 public:
  static constexpr std::size_t kWindow = 10;

  void reset() { *this = LivePadEstimate(); }
  void add(const Pad& pad) {
    ring_[next_] = pad;
    next_ = (next_ + 1) % kWindow;
    if (count_ < kWindow) ++count_;
  }
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.ring_);
    a.bounded(s.next_, 0, kWindow - 1, "the live estimate's ring position is out of range");
    a.bounded(s.count_, 0, kWindow, "the live estimate's count is out of range");
  }
  std::size_t count() const { return count_; }
  Pad value() const {
    if (count_ == 0) return {};
    double s[3] = {0, 0, 0};
    for (std::size_t i = 0; i < count_; ++i)
      for (std::size_t a = 0; a < 3; ++a) s[a] += ring_[i][a];
    const auto n = static_cast<double>(count_);
    return {static_cast<float>(s[0] / n), static_cast<float>(s[1] / n), static_cast<float>(s[2] / n)};
  }
  // How far the window's readings lie from their mean: the root mean square of their PAD distances.
  double spread() const {
    if (count_ == 0) return 0.0;
    const Pad m = value();
    double sum = 0.0;
    for (std::size_t i = 0; i < count_; ++i) {
      const double d = padDistance(ring_[i], m);
      sum += d * d;
    }
    return std::sqrt(sum / static_cast<double>(count_));
  }

 private:
  std::array<Pad, kWindow> ring_{};
  std::size_t next_ = 0, count_ = 0;
};

// The clip-final rule for one axis: sort all predictions by |x| descending and count signs (zero
// counts as positive); among the top three take the first whose sign is the strict majority sign;
// if there is one, final = 0.5 * that value + 0.5 * mean(all other predictions), else the plain
// mean. Only the count, the sum, the sign count and the three largest |x| are needed. Ties in |x|
// keep the earlier prediction first (a stable sort).
class ClipFinalAxis {
 public:
  void add(double x) {
    ++n_;
    sum_ += x;
    if (x >= 0.0) ++positive_;
    std::size_t at = filled_;
    while (at > 0 && std::abs(x) > std::abs(top_[at - 1])) --at;
    if (at < 3) {
      for (std::size_t i = std::min<std::size_t>(filled_, 2); i > at; --i) top_[i] = top_[i - 1];
      top_[at] = x;
      if (filled_ < 3) ++filled_;
    }
  }
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.n_, s.positive_, s.sum_, s.top_);
    a.bounded(s.filled_, 0, static_cast<std::int64_t>(s.top_.size()), "the clip-final estimate's count is out of range");
  }
  std::int64_t count() const { return n_; }
  double value() const {
    if (n_ == 0) return 0.0;
    if (n_ == 1) return sum_;
    const std::int64_t negative = n_ - positive_;
    const int majority = positive_ > negative ? 1 : (negative > positive_ ? -1 : 0);
    if (majority != 0) {
      for (std::size_t i = 0; i < filled_; ++i) {
        const int sign = top_[i] >= 0.0 ? 1 : -1;
        if (sign == majority) return 0.5 * top_[i] + 0.5 * (sum_ - top_[i]) / static_cast<double>(n_ - 1);
      }
    }
    return sum_ / static_cast<double>(n_);
  }

 private:
  std::int64_t n_ = 0, positive_ = 0;
  double sum_ = 0.0;
  std::array<double, 3> top_{};
  std::size_t filled_ = 0;
};

// The clip-final reading of a whole clip: the rule above per axis, over the keyframes after the first
// second once the clip is longer than two seconds. Why the warm-up: the first keyframes are read with
// almost no context and often catch the start from standing; their extreme readings then decide the
// rule (a neutral walk read -0.39 arousal forwards and -0.16 played backwards, where the same standing
// start came last, read with ten keyframes of context). Shorter clips keep every keyframe.
class ClipFinalPad {
 public:
  static constexpr std::int64_t kWarmupKeyframes = 6;  // 1 s of keyframes

  void reset() { *this = ClipFinalPad(); }
  void add(const Pad& pad) {
    for (std::size_t a = 0; a < 3; ++a) {
      all_[a].add(pad[a]);
      if (all_[a].count() > kWarmupKeyframes) settled_[a].add(pad[a]);
    }
  }
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.all_, s.settled_);
  }
  std::int64_t count() const { return all_[0].count(); }
  Pad value() const {
    const auto& axes = count() > 2 * kWarmupKeyframes ? settled_ : all_;
    return {static_cast<float>(axes[0].value()), static_cast<float>(axes[1].value()), static_cast<float>(axes[2].value())};
  }

 private:
  std::array<ClipFinalAxis, 3> all_{}, settled_{};
};

}  // namespace eemc
