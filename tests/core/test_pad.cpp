// PAD points: the distance between them and which ones a target may be.
#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include <eemc/core/pad.hpp>

using namespace eemc;

TEST_CASE("PAD: Euclidean distance over the three axes; axes by index", "[pad]") {
  const Pad a{0.1f, -0.2f, 0.3f}, b{-0.5f, 0.6f, 0.3f};
  CHECK(padDistance(a, b) == Approx(std::sqrt(0.36 + 0.64)).epsilon(1e-6));
  CHECK(padDistance(a, a) == 0.0);
  CHECK(padDistance(a, b) == padDistance(b, a));
  CHECK(a[0] == 0.1f);
  CHECK(a[1] == -0.2f);
  CHECK(a[2] == 0.3f);
  CHECK(Pad{0.1f, -0.2f, 0.3f} == a);
  CHECK_FALSE(a == b);
}

TEST_CASE("PAD: a valid target has every axis finite and in [-1, 1]", "[pad][errors]") {
  CHECK(isValidPad({-1.0f, 1.0f, 0.0f}));
  CHECK_FALSE(isValidPad({1.0001f, 0.0f, 0.0f}));
  CHECK_FALSE(isValidPad({0.0f, -1.0001f, 0.0f}));
  CHECK_FALSE(isValidPad({0.0f, 0.0f, std::numeric_limits<float>::quiet_NaN()}));
  CHECK_FALSE(isValidPad({std::numeric_limits<float>::infinity(), 0.0f, 0.0f}));
}
