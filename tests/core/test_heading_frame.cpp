// The heading frame: right, up and forward of a walking body from its pelvis and hips.
#include <catch2/catch.hpp>

#include <eemc/core/heading_frame.hpp>

using namespace eemc;

TEST_CASE("Heading frame: forward x up = right, independent of walking direction", "[skeleton][heading]") {
  for (double yaw : {0.0, 0.7, 2.0, -2.9}) {
    const Quat q = axisAngle({0, 1, 0}, yaw);
    const Vec3 pelvis(1, 0.9, -2);
    HeadingFrame f;
    REQUIRE(computeHeadingFrame(pelvis, pelvis + q * Vec3(0.1, -0.05, 0.0), pelvis + q * Vec3(-0.1, -0.05, 0.0), f));
    CHECK(glm::length(glm::cross(f.forward, f.up) - f.right) < 1e-12);
    // Facing +Z in the character's own frame: forward is the yawed +Z, right the yawed -X.
    CHECK(glm::length(f.forward - q * Vec3(0, 0, 1)) < 1e-12);
    const Vec3 local = f.toLocal(pelvis + q * Vec3(-0.3, 0.2, 0.5));
    CHECK(local.x == Approx(0.3));
    CHECK(local.y == Approx(0.2));
    CHECK(local.z == Approx(0.5));
    CHECK(glm::length(f.toWorld(local) - (pelvis + q * Vec3(-0.3, 0.2, 0.5))) < 1e-12);
  }
  HeadingFrame prev, f;
  prev.right = {0, 0, 1};
  prev.forward = {-1, 0, 0};
  CHECK_FALSE(computeHeadingFrame({0, 1, 0}, {0, 0.9, 0}, {0, 0.8, 0}, f, &prev));
  CHECK(f.right == prev.right);
}
