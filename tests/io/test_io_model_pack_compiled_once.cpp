// The pack reader compiled once (EEMC_MODEL_PACK_IMPLEMENTATION), in a test program whose other files
// use it header-only (eemc::eemc defines EEMC_MODEL_PACK_HEADER_ONLY): the two sets of functions live
// side by side, and the compiled-once one reads the shipped pack as the JSON bundle reads.
#undef EEMC_MODEL_PACK_HEADER_ONLY
#define EEMC_MODEL_PACK_IMPLEMENTATION
#include <catch2/catch.hpp>

#include <string>

#include <eemc/io/model_pack.hpp>
#include <eemc/models/emotion_labels.hpp>

#include "support/shipped_models.hpp"

using namespace eemc;

TEST_CASE("model pack compiled once: beside the header-only reader, it reads the shipped pack as the JSON bundle", "[pack]") {
  // Not the header-only function: this file's loadModelPack is eemc::loadModelPack itself.
  Result<ModelBundle> (*compiledOnce)(std::string_view, std::uintmax_t) = &eemc::loadModelPack;
  auto pack = compiledOnce(std::string(EEMC_SOURCE_DIR) + "/models/eemc-models.pack", kMaxModelFileBytes);
  REQUIRE(pack.ok());
  const ModelBundle& json = *test::shippedModels();
  for (const EmotionLabel& label : kEmotionLabels) {
    LmaFeatureVector fromPack{}, fromJson{};
    REQUIRE(pack->generateDirect(label.pad, fromPack).ok());
    REQUIRE(json.generateDirect(label.pad, fromJson).ok());
    CHECK(fromPack == fromJson);
    const Pad a = pack->classify(fromJson), b = json.classify(fromJson);
    CHECK((a.p == b.p && a.a == b.a && a.d == b.d));
  }
  auto missing = compiledOnce("/nonexistent/m.pack", kMaxModelFileBytes);
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.error().code == ErrorCode::kIoError);
}
