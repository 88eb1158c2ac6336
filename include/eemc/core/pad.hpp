#pragma once
// Pad: a point in Mehrabian's Pleasure-Arousal-Dominance space, each axis nominally in [-1, 1].
#include <cmath>
#include <cstddef>

namespace eemc {

struct Pad {
  float p = 0.0f;  // pleasure
  float a = 0.0f;  // arousal
  float d = 0.0f;  // dominance

  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.p, s.a, s.d);
  }
  constexpr float operator[](std::size_t axis) const { return axis == 0 ? p : (axis == 1 ? a : d); }
  friend constexpr bool operator==(const Pad&, const Pad&) = default;
};

inline constexpr std::size_t kPadAxes = 3;
inline constexpr const char* kPadAxisNames[kPadAxes] = {"pleasure", "arousal", "dominance"};

// Euclidean distance, in double so that ties between labels resolve the same way everywhere.
inline double padDistance(const Pad& x, const Pad& y) {
  const double dp = double(x.p) - double(y.p), da = double(x.a) - double(y.a), dd = double(x.d) - double(y.d);
  return std::sqrt(dp * dp + da * da + dd * dd);
}

// True when every axis is finite and within [-1, 1].
inline bool isValidPad(const Pad& x) {
  auto ok = [](float v) { return std::isfinite(v) && v >= -1.0f && v <= 1.0f; };
  return ok(x.p) && ok(x.a) && ok(x.d);
}

}  // namespace eemc
