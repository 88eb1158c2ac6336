// The real-time paths (forest predict, MLP predict with a workspace, bundle classify/generate) must not
// touch the heap (counted per thread by the test binary's allocation counter, alloc_counter.hpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <eemc/io/gradient_boosted_forest_json.hpp>
#include <eemc/io/mlp_json.hpp>
#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/gradient_boosted_forest.hpp>
#include <eemc/models/mlp.hpp>
#include <eemc/models/model_bundle.hpp>

#include "support/models_test_util.hpp"
#include "support/no_allocation_scope.hpp"

using namespace eemc;
using eemc_test::modelData;

TEST_CASE("no allocation in predict paths", "[noalloc][gbt][mlp][bundle]") {
  if (!eemc_test::allocationCountingAvailable()) {
    WARN("allocation counting is unavailable in sanitizer builds");
    return;
  }
  auto forest = eemc::loadGradientBoostedForest(modelData("gbt/d12_t8_missing.json"));
  auto mlp = eemc::loadMlp(modelData("mlp/tanh_scaled.json"));
  auto bundle = eemc::loadModelBundle(modelData("bundle/eemc-models.json"));
  REQUIRE(forest.ok());
  REQUIRE(mlp.ok());
  REQUIRE(bundle.ok());
  std::vector<float> row(8, 0.25f), rows(8 * 100, -0.5f), out(100);
  std::vector<double> in(4, 1.0), y(3);
  auto ws = mlp->makeWorkspace();
  auto gws = bundle->makeGeneratorWorkspace();
  LmaFeatureVector feats{}, gen{};
  float sink = 0;

  eemc_test::NoAllocationScope scope;
  for (int k = 0; k < 10; ++k) {
    sink += forest->predict(row);
    REQUIRE(forest->predictBatch(rows, out).ok());
    REQUIRE(mlp->predict(in, y, ws).ok());
    const Pad p = bundle->classify(feats);
    REQUIRE(bundle->generate(p, gen, gws).ok());
    REQUIRE(bundle->generateDirect(p, gen).ok());
  }
  CHECK(scope.allocations() == 0);
  CHECK(std::isfinite(sink));
}
