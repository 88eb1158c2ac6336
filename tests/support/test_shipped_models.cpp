// The shipped bundle, loaded once for the whole test binary (shipped_models.hpp).
#include <memory>
#include <string>

#include <catch2/catch.hpp>

#include <eemc/io/model_bundle_json.hpp>

#include "support/shipped_models.hpp"

namespace eemc::test {

std::shared_ptr<const ModelBundle> shippedModels() {
  static std::shared_ptr<const ModelBundle> models = [] {
    auto b = eemc::loadModelBundle(std::string(EEMC_SOURCE_DIR) + "/models/eemc-models.json");
    INFO((b.ok() ? std::string() : b.error().message));
    REQUIRE(b.ok());
    return std::make_shared<const ModelBundle>(std::move(b).value());
  }();
  return models;
}

}  // namespace eemc::test

TEST_CASE("shipped models: models/eemc-models.json loads once, with its generator, for every test", "[models]") {
  const auto first = eemc::test::shippedModels();
  REQUIRE(first);
  CHECK(first->hasGenerator());
  CHECK(first->hasDirectForests());
  CHECK(eemc::test::shippedModels().get() == first.get());
}
