// Rotation vectors, the shortest turn between directions, and the canonical frame's axis maps.
#include <cmath>

#include <catch2/catch.hpp>
#include <glm/gtc/quaternion.hpp>

#include <eemc/core/math.hpp>

using namespace eemc;

TEST_CASE("Rotation vectors: the series quaternion matches angle-axis, up to a quarter turn and beyond", "[math]") {
  const Vec3 axis = glm::normalize(Vec3(0.3, -0.8, 0.52));
  for (double angle : {0.0, 1e-12, 1e-6, 0.01, 0.3, 0.7, kPi / 4, kPi / 4 + 1e-9, 1.0, 2.5, kPi}) {
    const Quat expected = axisAngle(axis, angle);
    const Quat q = quatFromRotationVector(angle * axis);
    INFO("angle " << angle);
    const double tolerance = angle <= kPi / 4 ? 2e-16 : 1e-15;  // beyond: angle-axis of the vector's rounded length
    CHECK(std::abs(q.w - expected.w) < tolerance);
    CHECK(glm::length(Vec3(q.x, q.y, q.z) - Vec3(expected.x, expected.y, expected.z)) < tolerance);
    CHECK(std::abs(glm::length(glm::dvec4(q.w, q.x, q.y, q.z)) - 1.0) < 3e-16);
  }
}

TEST_CASE("Math: rotationVectorOf inverts quatFromRotationVector; q and -q give one vector", "[math]") {
  const Vec3 axis = glm::normalize(Vec3(-0.2, 0.4, 0.9));
  for (double angle : {1e-6, 0.3, 2.0, kPi - 1e-6}) {
    INFO(angle);
    const Quat q = quatFromRotationVector(axis * angle);
    CHECK(glm::length(rotationVectorOf(q) - axis * angle) < 1e-12);
    CHECK(glm::length(rotationVectorOf(-q) - axis * angle) < 1e-12);
  }
  CHECK(rotationVectorOf(Quat(1, 0, 0, 0)) == Vec3(0.0));
}

TEST_CASE("Math: rotationVectorBetween turns one direction onto the other, any lengths", "[math]") {
  const Vec3 u(2.0, 0.5, -1.0), v(-0.3, 3.0, 0.4);
  const Vec3 r = rotationVectorBetween(u, v);
  const Vec3 turned = quatFromRotationVector(r) * u;
  CHECK(glm::length(glm::normalize(turned) - glm::normalize(v)) < 1e-12);
  CHECK(std::abs(glm::dot(r, u)) < 1e-12);  // the shortest turn: about an axis normal to both
  CHECK(std::abs(glm::length(r) - std::acos(glm::dot(glm::normalize(u), glm::normalize(v)))) < 1e-12);
  CHECK(rotationVectorBetween(u, 3.0 * u) == Vec3(0.0));
  CHECK(rotationVectorBetween(Vec3(0.0), v) == Vec3(0.0));
}

TEST_CASE("Math: the canonical frame maps each up axis to +Y by a rotation, and back", "[math]") {
  const Vec3 p(0.7, -1.3, 2.1);
  for (Axis up : {Axis::kX, Axis::kY, Axis::kZ}) {
    CanonicalFrame f;
    f.up = up;
    f.metresPerUnit = 0.01;
    INFO(static_cast<int>(up));
    CHECK(glm::length(f.directionToCanonical(axisVector(up)) - Vec3(0, 1, 0)) < 1e-15);
    CHECK(glm::length(f.directionFromCanonical(f.directionToCanonical(p)) - p) < 1e-15);
    CHECK(glm::length(f.rotationToCanonical() * p - f.directionToCanonical(p)) < 1e-12);
    CHECK(glm::length(f.toCanonical(p) - 0.01 * f.directionToCanonical(p)) < 1e-15);
    CHECK(glm::length(f.fromCanonical(f.toCanonical(p)) - p) < 1e-12);
    // A rotation, not a mirror: handedness kept.
    const Vec3 x = f.directionToCanonical({1, 0, 0}), y = f.directionToCanonical({0, 1, 0}), z = f.directionToCanonical({0, 0, 1});
    CHECK(glm::dot(glm::cross(x, y), z) == Approx(1.0));
  }
  CHECK(degToRad(180.0) == Approx(kPi));
  CHECK(radToDeg(kPi / 2) == Approx(90.0));
}
