#pragma once
// The mixture of edits on screen while one blends into another. A new edit starts from exactly what is
// shown: the current mixture (earlier edits fading out, the current one fading in) is frozen as the
// "from" set and fades out together while the new one fades in, so nothing pops even when edits arrive
// faster than the transition time. At most kMaxFading earlier edits are kept; the faintest is dropped
// (by then its share is below 1/kMaxFading of the mix) and the kept ones take over its share, so the
// mix always sums to the edit's full weight. Fixed size: nothing here allocates.
#include <algorithm>
#include <array>
#include <cstddef>

#include <eemc/synthesis/edit_synthesis.hpp>

namespace eemc {

class EditBlend {
 public:
  static constexpr std::size_t kMaxFading = 3;

  explicit EditBlend(double transitionSeconds = 0.5) : transitionSeconds_(transitionSeconds), elapsed_(transitionSeconds) {}

  void setTransitionSeconds(double seconds) { transitionSeconds_ = seconds; }
  double transitionSeconds() const { return transitionSeconds_; }

  // Starts blending toward `next` (none: back to the unedited motion).
  void begin(const std::optional<SynthesizedEdit>& next) {
    const double b = progress();
    std::array<Fading, kMaxFading + 1> merged{};
    std::size_t m = 0;
    for (std::size_t i = 0; i < fadingCount_; ++i) merged[m++] = {fading_[i].edit, fading_[i].weight * (1.0 - b)};
    if (to_) merged[m++] = {*to_, b};
    for (std::size_t i = 1; i < m; ++i)  // strongest first; at most four entries
      for (std::size_t k = i; k > 0 && merged[k].weight > merged[k - 1].weight; --k) std::swap(merged[k], merged[k - 1]);
    fadingCount_ = 0;
    double all = 0.0, kept = 0.0;
    for (std::size_t i = 0; i < m; ++i) all += merged[i].weight;
    for (std::size_t i = 0; i < m && fadingCount_ < kMaxFading; ++i)
      if (merged[i].weight > 1e-9) kept += (fading_[fadingCount_++] = merged[i]).weight;
    for (std::size_t i = 0; i < fadingCount_; ++i) fading_[i].weight *= all / kept;
    to_ = next;
    elapsed_ = 0.0;
  }
  void advance(double dt) { elapsed_ += dt; }
  // Jumps to the end of the transition.
  void complete() { elapsed_ = transitionSeconds_; }

  // Progress of the transition, 0..1, eased (smoothstep: no velocity jump at either end).
  double progress() const {
    if (transitionSeconds_ <= 0.0) return 1.0;
    const double x = std::clamp(elapsed_ / transitionSeconds_, 0.0, 1.0);
    return x * x * (3.0 - 2.0 * x);
  }
  // Calls visit(edit, weight) for every edit with a share of the mix; returns the total share (0: none).
  template <class Visit>
  double forEach(Visit&& visit) const {
    const double b = progress();
    double total = 0.0;
    for (std::size_t i = 0; i < fadingCount_; ++i) {
      const double w = fading_[i].weight * (1.0 - b);
      if (w > 0.0) {
        visit(fading_[i].edit, w);
        total += w;
      }
    }
    if (to_ && b > 0.0) {
      visit(*to_, b);
      total += b;
    }
    return total;
  }
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.transitionSeconds_, s.elapsed_, s.to_);
    for (auto& f : s.fading_) a(f.edit, f.weight);
    a.bounded(s.fadingCount_, 0, kMaxFading, "the number of fading edits is out of range");
  }
  // The edit blending in (or shown), if any.
  const std::optional<SynthesizedEdit>& current() const { return to_; }

 private:
  struct Fading {
    SynthesizedEdit edit;
    double weight = 0.0;  // share of the mix when the current transition started
  };
  double transitionSeconds_ = 0.5;
  double elapsed_ = 0.0;
  std::optional<SynthesizedEdit> to_;
  std::array<Fading, kMaxFading> fading_{};
  std::size_t fadingCount_ = 0;
};

}  // namespace eemc
