// Mlp: parity with scikit-learn / numpy on the checked-in fixtures, shapes, workspace rules.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include <eemc/io/mlp_json.hpp>
#include <eemc/models/mlp.hpp>

#include "support/models_test_util.hpp"

using eemc::Mlp;
using eemc_test::modelData;

namespace {
Mlp fixtureMlp(const std::string& name) {
  auto m = eemc::loadMlp(modelData("mlp/" + name + ".json"));
  INFO((m.ok() ? std::string() : m.error().message));
  REQUIRE(m.ok());
  return std::move(m).value();
}
}  // namespace

TEST_CASE("mlp fixtures match the trainer's own predictions", "[mlp][parity]") {
  struct Case {
    const char* name;
    std::size_t in, out, rows;
    bool scaled;
  };
  const Case cases[] = {
      {"decoder_relu", 5, 25, 400, false},  // sklearn MLPRegressor, ReLU, decoder-shaped
      {"tanh_scaled", 4, 3, 1000, true},    // sklearn, tanh, with input/output StandardScaler
      {"logistic", 3, 1, 1000, false},      // sklearn, logistic hidden layer
      {"mixed_numpy", 5, 25, 200, false},   // the generator decoder's activations (docs/method.md, Generator), numpy reference
  };
  for (const auto& c : cases) {
    SECTION(c.name) {
      const Mlp mlp = fixtureMlp(c.name);
      CHECK(mlp.inputSize() == c.in);
      CHECK(mlp.outputSize() == c.out);
      CHECK(mlp.hasInputStandardiser() == c.scaled);
      CHECK(mlp.hasOutputDestandardiser() == c.scaled);
      const auto inputs = eemc_test::readCsv(modelData(std::string("mlp/") + c.name + ".inputs.csv"));
      const auto expected = eemc_test::readCsv(modelData(std::string("mlp/") + c.name + ".expected.csv"));
      REQUIRE(inputs.rows.size() == c.rows);
      REQUIRE(expected.rows.size() == c.rows);
      auto ws = mlp.makeWorkspace();
      std::vector<double> out(c.out);
      double maxErr = 0;
      for (std::size_t r = 0; r < c.rows; ++r) {
        REQUIRE(mlp.predict(inputs.rows[r], out, ws).ok());
        REQUIRE(expected.rows[r].size() == c.out);
        for (std::size_t k = 0; k < c.out; ++k) {
          const double err = eemc_test::parityError(out[k], expected.rows[r][k]);
          maxErr = std::max(maxErr, err);
        }
      }
      INFO(c.name << ": max relative error " << maxErr);
      CHECK(maxErr <= 1e-6);
      // The fixture outputs carry 10 significant digits; double evaluation should match to about that.
      CHECK(maxErr <= 1e-9);
    }
  }
}

TEST_CASE("mlp float overload agrees with the double one", "[mlp]") {
  const Mlp mlp = fixtureMlp("tanh_scaled");
  auto ws = mlp.makeWorkspace();
  const std::vector<float> inF = {1.5f, -2.25f, 7.0f, 0.125f};
  const std::vector<double> inD(inF.begin(), inF.end());
  std::vector<float> outF(3);
  std::vector<double> outD(3);
  REQUIRE(mlp.predict(inF, outF, ws).ok());
  REQUIRE(mlp.predict(inD, outD, ws).ok());
  for (int k = 0; k < 3; ++k) CHECK(outF[k] == static_cast<float>(outD[k]));
}

TEST_CASE("mlp evaluates a hand-written network exactly", "[mlp]") {
  // y = sigmoid(relu(W1 x + b1) . w2 + b2) with standardised input and de-standardised output.
  const char* text = R"({"format":"eemc-mlp","format_version":1,"input_size":2,
    "input_standardiser":{"mean":[1,2],"std":[2,4]},
    "layers":[{"weights":[[1,0],[0,-1],[1,1]],"bias":[0,0.5,-10],"activation":"relu"},
              {"weights":[[1,1,1]],"bias":[0],"activation":"sigmoid"}],
    "output_destandardiser":{"mean":[3],"std":[10]}})";
  auto mlp = eemc::parseMlp(text, "hand.json");
  REQUIRE(mlp.ok());
  auto ws = mlp->makeWorkspace();
  std::vector<double> out(1);
  REQUIRE(mlp->predict(std::vector<double>{5.0, 2.0}, out, ws).ok());
  // standardised x = (2, 0); hidden = relu(2, 0.5, -8) = (2, 0.5, 0); sigmoid(2.5) * 10 + 3.
  CHECK(out[0] == Approx(1.0 / (1.0 + std::exp(-2.5)) * 10.0 + 3.0).epsilon(1e-15));
}

TEST_CASE("mlp rejects wrong sizes and foreign workspaces at predict time", "[mlp]") {
  const Mlp mlp = fixtureMlp("decoder_relu");
  auto ws = mlp.makeWorkspace();
  std::vector<double> in(4), out(25);
  auto s = mlp.predict(in, out, ws);
  REQUIRE_FALSE(s.ok());
  CHECK_THAT(s.error().message, Catch::Contains("4 inputs"));
  Mlp::Workspace empty;
  in.resize(5);
  s = mlp.predict(in, out, empty);
  REQUIRE_FALSE(s.ok());
  CHECK_THAT(s.error().message, Catch::Contains("workspace"));
}

TEST_CASE("mlp: an overflowing layer is an error, even when a saturating activation would hide it", "[mlp]") {
  // 1e308 * 5 overflows; tanh(inf) would be a finite 1 and the answer a confident, meaningless value.
  const char* text = R"({"format":"eemc-mlp","format_version":1,"input_size":1,
    "layers":[{"weights":[[1e308]],"bias":[0],"activation":"tanh"},{"weights":[[1]],"bias":[0],"activation":"identity"}]})";
  auto mlp = eemc::parseMlp(text, "huge.json");
  REQUIRE(mlp.ok());
  auto ws = mlp->makeWorkspace();
  std::vector<double> out(1);
  REQUIRE(mlp->predict(std::vector<double>{1e-300}, out, ws).ok());  // finite products are fine
  const eemc::Status s = mlp->predict(std::vector<double>{5.0}, out, ws);
  REQUIRE_FALSE(s.ok());
  CHECK_THAT(s.error().message, Catch::Contains("layer 0 overflows"));
}
