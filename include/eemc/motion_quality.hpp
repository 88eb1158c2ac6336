#pragma once
// Motion-quality measures of an edit (issue 6's acceptance): foot skating and root-path deviation.
#include <algorithm>
#include <cmath>

#include <eemc/role_track.hpp>

namespace eemc {

// Mean horizontal speed (m/s) of the ankles while in ground contact: within 3 cm of the ankle's
// lowest height in the clip and moving up or down slower than 0.3 m/s. Both ankles pooled.
inline double footSkating(const RoleTrack& t) {
  double sum = 0.0;
  int n = 0;
  for (Role ankle : {Role::kLeftAnkle, Role::kRightAnkle}) {
    double lowest = 1e9;
    for (const auto& f : t.frames) lowest = std::min(lowest, f[index(ankle)].y);
    for (std::size_t i = 1; i < t.frames.size(); ++i) {
      const Vec3 a = t.frames[i - 1][index(ankle)], b = t.frames[i][index(ankle)];
      if (b.y > lowest + 0.03 || std::abs(b.y - a.y) / t.frameTime > 0.3) continue;
      sum += std::hypot(b.x - a.x, b.z - a.z) / t.frameTime;
      ++n;
    }
  }
  return n ? sum / n : 0.0;
}

// Largest horizontal distance (m) between the two tracks' pelvis positions on the same frame.
inline double maxRootPathDeviation(const RoleTrack& a, const RoleTrack& b) {
  double m = 0.0;
  const std::size_t n = std::min(a.frames.size(), b.frames.size());
  for (std::size_t f = 0; f < n; ++f) {
    const Vec3 d = b.frames[f][index(Role::kPelvis)] - a.frames[f][index(Role::kPelvis)];
    m = std::max(m, std::hypot(d.x, d.z));
  }
  return m;
}

}  // namespace eemc
