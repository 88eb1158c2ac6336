#pragma once
// The model bundle shipped in models/, loaded once per test binary and shared (it is immutable).
#include <memory>
#include <string>

#include <catch2/catch.hpp>

#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/model_bundle.hpp>

namespace eemc::test {

inline std::shared_ptr<const ModelBundle> shippedModels() {
  static std::shared_ptr<const ModelBundle> models = [] {
    auto b = eemc::loadModelBundle(std::string(EEMC_SOURCE_DIR) + "/models/eemc-models.json");
    INFO((b.ok() ? std::string() : b.error().message));
    REQUIRE(b.ok());
    return std::make_shared<const ModelBundle>(std::move(b).value());
  }();
  return models;
}

}  // namespace eemc::test
