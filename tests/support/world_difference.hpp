#pragma once
// How far two poses of one skeleton are apart: the largest distance between a joint's world positions.
#include <algorithm>
#include <vector>

#include <eemc/bvh/skeleton.hpp>
#include <eemc/core/pose.hpp>

namespace eemc::test {

inline double maxWorldDifference(const Skeleton& s, const Pose& a, const Pose& b) {
  const auto n = static_cast<std::size_t>(s.jointCount());
  std::vector<Vec3> pa(n), pb(n);
  std::vector<Quat> ra(n), rb(n);
  forwardKinematics(s, a, pa, ra);
  forwardKinematics(s, b, pb, rb);
  double m = 0.0;
  for (std::size_t j = 0; j < n; ++j) m = std::max(m, glm::length(pa[j] - pb[j]));
  return m;
}

}  // namespace eemc::test
