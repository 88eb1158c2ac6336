#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <eemc/analysis/feature_context.hpp>
#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/model_bundle.hpp>

#include "support/shared_data.hpp"

using namespace eemc;

TEST_CASE("FeatureContext: mean of the last N keyframes, fewer at the start", "[context]") {
  FeatureContext ctx(3);
  LmaFeatureVector f{};
  for (int k = 1; k <= 6; ++k) {
    f.fill(static_cast<float>(k));
    f[24] = static_cast<float>(-k);
    ctx.add(f);
    const int first = std::max(1, k - 2);
    const double mean = (first + k) / 2.0;
    CHECK(ctx.mean()[0] == Approx(mean));
    CHECK(ctx.mean()[24] == Approx(-mean));
  }
  CHECK(ctx.count() == 3);
  ctx.reset();
  f.fill(7.0f);
  ctx.add(f);
  CHECK(ctx.mean()[3] == 7.0f);
}

TEST_CASE("Model bundle: classifier_context is validated against the forests", "[context][bundle][errors]") {
  const std::filesystem::path src = std::filesystem::path(EEMC_TEST_DATA_DIR) / "models" / "bundle";
  const std::filesystem::path dir = test::tmpPath("context-bundle");
  std::filesystem::remove_all(dir);
  std::filesystem::copy(src, dir, std::filesystem::copy_options::recursive);
  std::ifstream in(dir / "eemc-models.json");
  nlohmann::json manifest = nlohmann::json::parse(in);
  in.close();
  auto loadWith = [&](const nlohmann::json& context) {
    nlohmann::json m = manifest;
    m["classifier_context"] = context;
    std::ofstream(dir / "eemc-models.json") << m.dump();
    return eemc::loadModelBundle(dir / "eemc-models.json");
  };
  // The fixture's forests read the 25 features only: a context bundle needs 50 inputs.
  auto wide = loadWith({{"windows", 10}});
  REQUIRE_FALSE(wide.ok());
  CHECK_THAT(wide.error().message, Catch::Contains("classifier.pleasure"));
  CHECK_THAT(wide.error().message, Catch::Contains("expected 50"));
  auto zero = loadWith({{"windows", 0}});
  REQUIRE_FALSE(zero.ok());
  CHECK_THAT(zero.error().message, Catch::Contains("classifier_context.windows"));
  auto text = loadWith({{"windows", "ten"}});
  REQUIRE_FALSE(text.ok());
  CHECK_THAT(text.error().message, Catch::Contains("classifier_context.windows"));
  // Without the key the same bundle loads and has no context.
  std::ofstream(dir / "eemc-models.json") << manifest.dump();
  auto plain = eemc::loadModelBundle(dir / "eemc-models.json");
  REQUIRE(plain.ok());
  CHECK(plain->classifierContextWindows() == 0);
}
