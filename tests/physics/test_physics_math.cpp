// The physics character's rotation helpers: glm <-> Bullet conversions, the quaternion log and exp,
// the rotation between two directions, the twist about an axis and the angle between rotations.
#include <catch2/catch.hpp>

#include <eemc/core/math.hpp>
#include <eemc/physics/physics_math.hpp>

using namespace eemc;
using namespace eemc::physics::detail;

TEST_CASE("Physics math: vectors and quaternions survive glm -> Bullet -> glm (Bullet's float precision)", "[physics]") {
  const Vec3 v(0.25, -1.5, 3.125);
  CHECK(glm::length(fromBt(toBt(v)) - v) < 1e-6);
  const Quat q = axisAngle(glm::normalize(Vec3(0.3, -0.8, 0.5)), 2.2);
  const Quat back = fromBt(toBt(q));
  CHECK(std::abs(glm::dot(back, q)) == Approx(1.0).margin(1e-6));
  CHECK(glm::length(glm::dvec4(back.w, back.x, back.y, back.z)) == Approx(1.0).margin(1e-12));  // renormalised
  // Bullet's order is (x, y, z, w), glm's constructor (w, x, y, z): the components must not swap.
  const btQuaternion b = toBt(Quat(0.5, 0.1, 0.2, 0.3));
  CHECK(b.w() == Approx(0.5));
  CHECK(b.x() == Approx(0.1));
  CHECK(b.z() == Approx(0.3));
}

TEST_CASE("Physics math: logQuat and expQuat invert each other; q and -q have one log", "[physics]") {
  const Vec3 axis = glm::normalize(Vec3(-0.2, 0.4, 0.9));
  for (double angle : {0.0, 1e-9, 0.01, 0.7, 2.0, kPi - 1e-6}) {
    INFO("angle " << angle);
    const Vec3 r = axis * angle;
    const Quat q = expQuat(r);
    CHECK(std::abs(glm::dot(q, axisAngle(axis, angle))) == Approx(1.0).margin(1e-12));
    CHECK(glm::length(logQuat(q) - r) < 1e-9);
    CHECK(glm::length(logQuat(-q) - r) < 1e-9);
  }
  // More than half a turn comes back the shorter way round.
  const Vec3 longWay = logQuat(axisAngle(axis, 1.5 * kPi));
  CHECK(glm::length(longWay + axis * (0.5 * kPi)) < 1e-9);
}

TEST_CASE("Physics math: rotationBetween takes one direction onto the other, opposite ones included", "[physics]") {
  const Vec3 up(0, 1, 0);
  for (const Vec3& to : {Vec3(1, 0, 0), glm::normalize(Vec3(0.3, -0.4, 0.8)), Vec3(0, 1, 0), Vec3(0, -1, 0)}) {
    INFO(to.x << " " << to.y << " " << to.z);
    const Quat q = rotationBetween(up, to);
    CHECK(glm::length(q * up - to) < 1e-9);
    CHECK(glm::length(glm::dvec4(q.w, q.x, q.y, q.z)) == Approx(1.0).margin(1e-12));
  }
  // Antiparallel to X (where the first fallback axis is degenerate) too.
  CHECK(glm::length(rotationBetween(Vec3(1, 0, 0), Vec3(-1, 0, 0)) * Vec3(1, 0, 0) - Vec3(-1, 0, 0)) < 1e-9);
}

TEST_CASE("Physics math: twistAngle keeps the turn about the axis and drops the swing", "[physics]") {
  const Vec3 axis(1, 0, 0), across = glm::normalize(Vec3(0, 0.6, 0.8));
  CHECK(twistAngle(axisAngle(axis, 0.9), axis) == Approx(0.9));
  CHECK(twistAngle(axisAngle(axis, -1.2), axis) == Approx(-1.2));
  CHECK(twistAngle(axisAngle(across, 0.5), axis) == Approx(0.0).margin(1e-12));
  // q = swing * twist with the swing about an axis across the twist's.
  CHECK(twistAngle(axisAngle(across, 0.5) * axisAngle(axis, 0.9), axis) == Approx(0.9));
  // Wrapped into (-pi, pi].
  const double a = twistAngle(axisAngle(axis, 1.5 * kPi), axis);
  CHECK(a == Approx(-0.5 * kPi));
}

TEST_CASE("Physics math: rotationAngle is the angle between two rotations, whatever the sign", "[physics]") {
  const Quat a = axisAngle(glm::normalize(Vec3(0.1, 0.9, -0.3)), 0.8);
  const Quat b = a * axisAngle(Vec3(0, 0, 1), 0.3);
  CHECK(rotationAngle(a, b) == Approx(0.3));
  CHECK(rotationAngle(a, -b) == Approx(0.3));
  CHECK(rotationAngle(a, a) == Approx(0.0).margin(1e-6));
  CHECK(rotationAngle(Quat(1, 0, 0, 0), axisAngle(Vec3(1, 0, 0), kPi)) == Approx(kPi));
}
