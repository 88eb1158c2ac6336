#pragma once
// A deliberately naive, independent re-implementation of the LMA features (docs/method.md) used as an oracle by the LMA
// tests. It shares no code with include/eemc/analysis/lma_feature_extractor.hpp: it works on the whole
// sequence at once, finds each window's end by scanning sample times, re-collects the window's
// samples by index, builds the heading frame from a yaw angle (atan2) instead of basis vectors,
// measures every distance and area in that frame (as the definition literally says) and computes everything
// in double. Only the role enum and the glm vector type are shared.
#include <array>
#include <cmath>
#include <vector>

#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/math.hpp>

namespace lma_ref {

using eemc::Role;
using eemc::Vec3;
using Frame = eemc::PerRole<Vec3>;

struct Window {
  std::size_t startSample = 0, endSample = 0;
  double tStart = 0, tEnd = 0;
  std::array<double, 25> f{};
};

inline const Vec3& at(const Frame& p, Role r) { return p[static_cast<std::size_t>(r)]; }

inline double len(const Vec3& v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }

// Heading-frame coordinates: yaw that maps the horizontal (right hip − left hip) direction onto +x.
inline Frame toHeading(const Frame& p) {
  const Vec3 o = at(p, Role::kPelvis);
  const Vec3 lat = at(p, Role::kRightHip) - at(p, Role::kLeftHip);
  const double yaw = std::atan2(lat.z, lat.x);  // angle of "right" in the x-z plane
  const double c = std::cos(yaw), s = std::sin(yaw);
  Frame out;
  for (std::size_t r = 0; r < p.size(); ++r) {
    const Vec3 d = p[r] - o;
    // Rotate about y by +yaw: takes (cos yaw, 0, sin yaw) to (1, 0, 0).
    out[r] = Vec3(c * d.x + s * d.z, d.y, -s * d.x + c * d.z);
  }
  return out;
}

inline double dist(const Frame& h, Role a, Role b) { return len(at(h, a) - at(h, b)); }

inline double area(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u = b - a, v = c - a;
  const Vec3 x(u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x);
  return 0.5 * len(x);
}

inline double box(const Frame& h, const std::vector<Role>& roles) {
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (Role r : roles) {
    const Vec3 v = at(h, r);
    const double c[3] = {v.x, v.y, v.z};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], c[k]);
      hi[k] = std::max(hi[k], c[k]);
    }
  }
  return (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
}

// Features 0..14 of one sample, unnormalised.
inline std::array<double, 15> sampleValues(const Frame& world) {
  const Frame h = toHeading(world);
  using R = Role;
  std::vector<Role> all;
  for (std::size_t r = 0; r < eemc::kRoleCount; ++r) all.push_back(static_cast<Role>(r));
  return {
      dist(h, R::kLeftWrist, R::kRightWrist),
      dist(h, R::kLeftWrist, R::kPelvis),
      dist(h, R::kRightWrist, R::kPelvis),
      dist(h, R::kLeftAnkle, R::kRightAnkle),
      dist(h, R::kLeftWrist, R::kChest),
      dist(h, R::kRightWrist, R::kChest),
      dist(h, R::kLeftElbow, R::kPelvis),
      dist(h, R::kRightElbow, R::kPelvis),
      dist(h, R::kChest, R::kPelvis),
      dist(h, R::kNeck, R::kChest),
      box(h, all),
      box(h, {R::kPelvis, R::kLeftHip, R::kRightHip, R::kLeftKnee, R::kRightKnee, R::kLeftAnkle, R::kRightAnkle}),
      box(h, {R::kPelvis, R::kChest, R::kNeck, R::kLeftShoulder, R::kRightShoulder, R::kLeftElbow, R::kRightElbow, R::kLeftWrist, R::kRightWrist}),
      area(at(h, R::kLeftWrist), at(h, R::kRightWrist), at(h, R::kNeck)),
      area(at(h, R::kLeftAnkle), at(h, R::kRightAnkle), at(h, R::kPelvis))};
}

// times[i] is the time of frames[i] (times[0] = 0).
inline std::vector<Window> windows(const std::vector<Frame>& frames, const std::vector<double>& times, double L) {
  std::vector<Window> out;
  if (frames.empty()) return out;
  const Role tracked[5] = {Role::kLeftWrist, Role::kRightWrist, Role::kLeftAnkle, Role::kRightAnkle, Role::kNeck};
  Vec3 vPrev[5] = {Vec3(0.0), Vec3(0.0), Vec3(0.0), Vec3(0.0), Vec3(0.0)};
  std::size_t start = 0;
  for (int w = 1;; ++w) {
    const double b = w / 6.0;
    std::size_t end = start + 1;
    while (end < frames.size() && !(times[end] >= b - 0.5 * (times[end] - times[end - 1]))) ++end;
    if (end >= frames.size()) break;
    Window win;
    win.startSample = start;
    win.endSample = end;
    win.tStart = times[start];
    win.tEnd = times[end];
    const std::size_t first = (w == 1) ? 0 : start + 1;
    std::array<double, 15> sum{}, mx{};
    mx.fill(-1e300);
    for (std::size_t i = first; i <= end; ++i) {
      const auto q = sampleValues(frames[i]);
      for (int k = 0; k < 15; ++k) {
        sum[k] += q[k];
        mx[k] = std::max(mx[k], q[k]);
      }
    }
    const double n = static_cast<double>(end - first + 1);
    const double powL[4] = {1.0, L, L * L, L * L * L};
    for (int k = 0; k < 15; ++k) {
      const int dim = (k >= 10 && k <= 12) ? 3 : (k >= 13 ? 2 : 1);
      const double agg = (k == 0 || k == 3) ? mx[k] : sum[k] / n;
      win.f[k] = agg / powL[dim];
    }
    const double T = win.tEnd - win.tStart;
    for (int j = 0; j < 5; ++j) {
      const Vec3 v = (at(frames[end], tracked[j]) - at(frames[start], tracked[j])) / (T * L);
      win.f[15 + j] = len(v);
      win.f[20 + j] = len(v - vPrev[j]) / T;
      vPrev[j] = v;
    }
    out.push_back(win);
    start = end;
  }
  return out;
}

inline std::vector<double> uniformTimes(std::size_t n, double dt) {
  std::vector<double> t(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) t[i] = t[i - 1] + dt;
  return t;
}

}  // namespace lma_ref
