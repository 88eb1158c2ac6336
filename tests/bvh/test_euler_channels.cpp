// BVH rotation channels: Euler angles in any of the six axis orders, composed and taken apart again.
#include <array>
#include <cmath>

#include <catch2/catch.hpp>

#include <eemc/bvh/euler_channels.hpp>

using namespace eemc;

TEST_CASE("Euler channels: decompose inverts compose in all six orders", "[bvh][euler]") {
  const std::array<std::array<int, 3>, 6> orders = {{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (const auto& axes : orders) {
    for (const std::array<double, 3> deg : {std::array<double, 3>{10.0, -35.0, 120.0}, {-170.0, 60.0, 5.0}, {0.0, 0.0, 0.0}}) {
      INFO(axes[0] << axes[1] << axes[2] << " " << deg[0] << " " << deg[1] << " " << deg[2]);
      const Quat q = composeEulerDegrees(axes, deg);
      const auto back = decomposeEulerDegrees(q, axes);
      for (int i = 0; i < 3; ++i) CHECK(back[static_cast<std::size_t>(i)] == Approx(deg[static_cast<std::size_t>(i)]).margin(1e-9));
    }
  }
}

TEST_CASE("Euler channels: at gimbal lock the angles differ but the rotation is the same", "[bvh][euler]") {
  const std::array<int, 3> zxy = {2, 0, 1};
  const Quat q = composeEulerDegrees(zxy, std::array<double, 3>{30.0, 90.0, 40.0});
  const Quat r = composeEulerDegrees(zxy, decomposeEulerDegrees(q, zxy));
  CHECK(std::abs(std::abs(q.w * r.w + q.x * r.x + q.y * r.y + q.z * r.z) - 1.0) < 1e-12);
}

TEST_CASE("Euler channels: the first channel is the outermost turn (BVH order)", "[bvh][euler]") {
  const std::array<int, 3> zxy = {2, 0, 1};
  const Quat q = composeEulerDegrees(zxy, std::array<double, 3>{90.0, 90.0, 0.0});
  // Z then X, intrinsic: the X turn happens in the Z-turned frame, so +Y ends on +Z... applied to +Y:
  const Vec3 y = q * Vec3(0, 1, 0);
  const Vec3 expected = axisAngle({0, 0, 1}, kPi / 2) * (axisAngle({1, 0, 0}, kPi / 2) * Vec3(0, 1, 0));
  CHECK(glm::length(y - expected) < 1e-12);
}
