// ModelBundle's compositions: classify (standardise, then the three forests) and generate (latent
// forests and decoder, or the direct forests) equal the Python reference on the synthetic bundle of
// tests/data/models/bundle (made by tools/fixtures/make_parity_fixtures.py with tools/train/eemc_export.py).
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>

#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/model_bundle.hpp>

#include "support/models_test_util.hpp"

using namespace eemc;
using eemc_test::modelData;

namespace {
const std::string kManifest = modelData("bundle/eemc-models.json");
}  // namespace

TEST_CASE("bundle: classify and generate equal the Python pipeline", "[bundle][parity]") {
  auto b = eemc::loadModelBundle(kManifest);
  REQUIRE(b.ok());
  const auto in = eemc_test::readCsv(modelData("bundle/classify_inputs.csv"));
  const auto want = eemc_test::readCsv(modelData("bundle/classify_expected.csv"));
  REQUIRE(in.rows.size() == 20);
  for (std::size_t r = 0; r < in.rows.size(); ++r) {
    LmaFeatureVector raw;
    for (std::size_t i = 0; i < kLmaFeatureCount; ++i) raw[i] = static_cast<float>(in.rows[r][i]);
    const Pad pad = b->classify(raw);
    // Standardisation rounds like numpy + XGBoost, so even the composed result is bit-exact.
    CHECK(pad.p == static_cast<float>(want.rows[r][0]));
    CHECK(pad.a == static_cast<float>(want.rows[r][1]));
    CHECK(pad.d == static_cast<float>(want.rows[r][2]));
  }
  const auto gen = eemc_test::readCsv(modelData("bundle/generate_expected.csv"));
  const auto direct = eemc_test::readCsv(modelData("bundle/generate_direct_expected.csv"));
  REQUIRE(gen.rows.size() == kEmotionLabels.size());
  auto ws = b->makeGeneratorWorkspace();
  double maxErr = 0, maxErrDirect = 0;
  for (std::size_t r = 0; r < kEmotionLabels.size(); ++r) {
    LmaFeatureVector out, outDirect;
    REQUIRE(b->generate(kEmotionLabels[r].pad, out, ws).ok());
    REQUIRE(b->generateDirect(kEmotionLabels[r].pad, outDirect).ok());
    for (std::size_t i = 0; i < kLmaFeatureCount; ++i) {
      maxErr = std::max(maxErr, eemc_test::parityError(out[i], gen.rows[r][i]));
      maxErrDirect = std::max(maxErrDirect, eemc_test::parityError(outDirect[i], direct.rows[r][i]));
    }
  }
  INFO("generate max rel err " << maxErr << ", direct " << maxErrDirect);
  CHECK(maxErr <= 1e-6);
  CHECK(maxErrDirect <= 1e-6);
}
