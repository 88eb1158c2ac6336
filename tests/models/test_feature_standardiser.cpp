// The features' standardiser: z = (x - mean) / std as trained, checked at load, and its inverse.
#include <cmath>
#include <limits>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/models/feature_standardiser.hpp>

using namespace eemc;

TEST_CASE("Standardiser: standardise and destandardise are inverses", "[standardiser]") {
  auto s = FeatureStandardiser::create({1.0, -2.0, 0.5}, {2.0, 0.5, 4.0});
  REQUIRE(s.ok());
  const std::vector<float> raw = {3.0f, -1.0f, 0.5f};
  std::vector<float> z(3);
  s->standardise(raw, z);
  CHECK(z[0] == Approx(1.0));
  CHECK(z[1] == Approx(2.0));
  CHECK(z[2] == Approx(0.0));
  std::vector<double> zd(z.begin(), z.end()), back(3);
  s->destandardise(zd, back);
  for (std::size_t i = 0; i < 3; ++i) CHECK(back[i] == Approx(raw[i]));
}

TEST_CASE("Standardiser: a feature that never varied keeps its offset and a unit scale", "[standardiser]") {
  auto s = FeatureStandardiser::create({5.0, 1.0}, {0.0, 1e-9});
  REQUIRE(s.ok());
  CHECK(s->degenerateFeatures() == std::vector<std::size_t>{0, 1});
  CHECK(s->scale() == std::vector<double>{1.0, 1.0});
  std::vector<float> z(2);
  s->standardise(std::vector<float>{6.0f, 1.0f}, z);
  CHECK(z[0] == 1.0f);
  CHECK(z[1] == 0.0f);
}

TEST_CASE("Standardiser: inconsistent or non-finite statistics are refused, naming the entry", "[standardiser][errors]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THAT(FeatureStandardiser::create({1.0, 2.0}, {1.0}).error().message, Catch::Contains("mean has 2 entries and std 1"));
  CHECK_FALSE(FeatureStandardiser::create({}, {}).ok());
  CHECK_THAT(FeatureStandardiser::create({0.0, nan}, {1.0, 1.0}).error().message, Catch::Contains("mean[1]"));
  CHECK_THAT(FeatureStandardiser::create({0.0, 0.0}, {1.0, -1.0}).error().message, Catch::Contains("std[1]"));
  CHECK_THAT(FeatureStandardiser::create({0.0}, {std::numeric_limits<double>::infinity()}).error().message, Catch::Contains("std[0]"));
}
