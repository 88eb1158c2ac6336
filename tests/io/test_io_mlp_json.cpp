// Reading eemc-mlp JSON files (io/mlp_json.hpp): each bad file gives a clear error naming the file and
// the field, never a crash or a hang.
#include <catch2/catch.hpp>

#include <string>

#include <eemc/io/mlp_json.hpp>
#include <eemc/models/mlp.hpp>

#include "support/models_test_util.hpp"

using eemc::ErrorCode;
using Json = nlohmann::json;

namespace {

const Json& goodMlp() {
  static const Json j = Json::parse(eemc_test::readFile(eemc_test::modelData("mlp/tanh_scaled.json")));
  return j;
}

eemc::Error mlpError(const std::string& text) {
  auto r = eemc::parseMlp(text, "net.json");
  REQUIRE_FALSE(r.ok());
  return r.error();
}
eemc::Error mlpError(const Json& j) { return mlpError(j.dump()); }

using Catch::Contains;

}  // namespace

TEST_CASE("bad mlp: the unmodified fixture loads (control)", "[mlp][bad-input]") { CHECK(eemc::parseMlp(goodMlp().dump(), "net.json").ok()); }

TEST_CASE("bad mlp: truncated JSON and wrong types", "[mlp][bad-input]") {
  const std::string text = goodMlp().dump();
  auto e = mlpError(text.substr(0, text.size() / 2));
  CHECK(e.code == ErrorCode::kParseError);
  CHECK_THAT(e.message, Contains("net.json: ") && Contains("parse error"));
  Json m = goodMlp();
  m["layers"][1]["bias"] = "0";
  CHECK_THAT(mlpError(m).message, Contains("net.json: layers[1].bias: expected an array, got string"));
  m = goodMlp();
  m["layers"][0]["weights"][3][2] = true;
  CHECK_THAT(mlpError(m).message, Contains("layers[0].weights[3][2]: expected a number, got boolean"));
  m = goodMlp();
  m["format"] = "keras";
  CHECK_THAT(mlpError(m).message, Contains("format: expected \"eemc-mlp\""));
  m = goodMlp();
  m["layers"][2]["activation"] = "gelu";
  CHECK_THAT(mlpError(m).message, Contains("layers[2].activation: unknown activation 'gelu'"));
  m = goodMlp();
  m["format_version"] = 2;
  CHECK_THAT(mlpError(m).message, Contains("format_version: unsupported version 2"));
}

TEST_CASE("bad mlp: shape mismatches", "[mlp][bad-input]") {
  Json m = goodMlp();  // 4 -> 12 -> 8 -> 3
  m["layers"][1]["weights"][5].erase(0);
  auto e = mlpError(m);
  CHECK(e.code == ErrorCode::kValidationError);
  CHECK_THAT(e.message, Contains("layers[1].weights[5]: has 11 columns, the layer input has 12 (previous layer's outputs)"));
  m = goodMlp();
  m["input_size"] = 5;
  CHECK_THAT(mlpError(m).message, Contains("layers[0].weights[0]: has 4 columns, the layer input has 5 (input_size)"));
  m = goodMlp();
  m["layers"][2]["bias"].push_back(0.0);
  CHECK_THAT(mlpError(m).message, Contains("layers[2].bias: has 4 entries, weights have 3 rows"));
  m = goodMlp();
  m["output_destandardiser"]["std"].erase(0);
  CHECK_THAT(mlpError(m).message, Contains("output_destandardiser: mean has 3 and std 2 entries, expected 3"));
  m = goodMlp();
  m["input_standardiser"]["std"][1] = 0.0;
  CHECK_THAT(mlpError(m).message, Contains("input_standardiser.std[1]: must be positive"));
  m = goodMlp();
  m["layers"] = Json::array();
  CHECK_THAT(mlpError(m).message, Contains("layers: needs at least one layer"));
}

TEST_CASE("bad mlp: NaN and infinite weights", "[mlp][bad-input]") {
  // JSON has no NaN; Python's json.dumps writes it anyway (allow_nan=True), so say what it is.
  std::string text = goodMlp().dump();
  const auto pos = text.find("\"weights\":[[") + 12;
  std::string withNan = text.substr(0, pos) + "NaN," + text.substr(pos);
  auto e = mlpError(withNan);
  CHECK(e.code == ErrorCode::kParseError);
  CHECK_THAT(e.message, Contains("net.json: ") && Contains("NaN and Infinity are not JSON numbers"));
  Json m = goodMlp();
  m["layers"][0]["weights"][0][0] = 1.0;
  std::string t2 = m.dump();
  const auto p2 = t2.find("\"weights\":[[") + 12;
  t2 = t2.substr(0, p2) + "1e999" + t2.substr(t2.find(',', p2));
  CHECK_THAT(mlpError(t2).message, Contains("net.json: number overflow parsing '1e999'"));
  m = goodMlp();
  m["layers"][1]["bias"][2] = "nan";
  CHECK_THAT(mlpError(m).message, Contains("layers[1].bias[2]: expected a number, got string"));
}
