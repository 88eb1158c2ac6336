// eemc predict: output format, header and missing-value handling, exit codes for bad input.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <eemc/io/gradient_boosted_forest_json.hpp>
#include <eemc/models/gradient_boosted_forest.hpp>
#include <eemc/models/mlp.hpp>
#include <nlohmann/json.hpp>

#include "support/models_test_util.hpp"

using eemc_test::modelData;

#ifdef EEMC_CLI_PATH
namespace {

struct PredictRun {
  int code = -1;
  std::string out, err;
};

PredictRun runCli(const std::string& args) {
  const std::string dir = std::string(EEMC_TEST_TMP_DIR) + "/cli_predict";
  std::filesystem::create_directories(dir);
  const std::string out = dir + "/stdout.txt", err = dir + "/stderr.txt";
  const std::string cmd = std::string("\"") + EEMC_CLI_PATH + "\" " + args + " >\"" + out + "\" 2>\"" + err + "\"";
  PredictRun r;
  const int status = std::system(cmd.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = eemc_test::readFile(out);
  r.err = eemc_test::readFile(err);
  return r;
}

std::string writeTmp(const std::string& name, const std::string& content) {
  const std::string dir = std::string(EEMC_TEST_TMP_DIR) + "/cli_predict";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string line;
  while (std::getline(ss, line)) out.push_back(line);
  return out;
}

std::string q(const std::string& path) { return "\"" + path + "\""; }

}  // namespace

TEST_CASE("cli predict: forest output equals XGBoost's predictions", "[cli][gbt]") {
  const auto r = runCli("predict --model " + q(modelData("gbt/d6_t30_base.json")) + " --input " + q(modelData("gbt/rows.csv")));
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto got = lines(r.out);
  const auto want = eemc_test::readCsv(modelData("gbt/expected.csv"), true);
  std::size_t col = 0;
  while (want.header[col] != "d6_t30_base") ++col;
  REQUIRE(got.size() == want.rows.size());
  std::size_t exact = 0;
  for (std::size_t i = 0; i < got.size(); ++i) exact += std::strtof(got[i].c_str(), nullptr) == static_cast<float>(want.rows[i][col]);
  CHECK(exact == got.size());  // 9 significant digits round-trip float32
}

TEST_CASE("cli predict: MLP rows, comma-separated outputs, header skipped", "[cli][mlp]") {
  const auto in = eemc_test::readFile(modelData("mlp/tanh_scaled.inputs.csv"));
  const std::string withHeader = writeTmp("tanh_header.csv", "a, b, c, d\r\n" + in);
  for (const std::string& input : {modelData("mlp/tanh_scaled.inputs.csv"), withHeader}) {
    const auto r = runCli("predict --model " + q(modelData("mlp/tanh_scaled.json")) + " --input " + q(input));
    INFO(r.err);
    REQUIRE(r.code == 0);
    const auto got = eemc_test::readCsv(writeTmp("tanh_out.csv", r.out));
    const auto want = eemc_test::readCsv(modelData("mlp/tanh_scaled.expected.csv"));
    REQUIRE(got.rows.size() == want.rows.size());
    double maxErr = 0;
    for (std::size_t i = 0; i < got.rows.size(); ++i) {
      REQUIRE(got.rows[i].size() == 3);
      for (int k = 0; k < 3; ++k) maxErr = std::max(maxErr, eemc_test::parityError(got.rows[i][k], want.rows[i][k]));
    }
    CHECK(maxErr <= 1e-6);
  }
}

TEST_CASE("cli predict: empty fields and nan are missing values", "[cli][gbt]") {
  auto forest = eemc::loadGradientBoostedForest(modelData("gbt/d12_t8_missing.json"));
  REQUIRE(forest.ok());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<std::vector<float>> rows = {
      {0.5f, nan, -1.25f, 2.0f, nan, 3.0f, 0.0f, 1.0f},
      {nan, nan, nan, nan, nan, nan, nan, nan},
      {0.5f, 1.0f, -1.25f, 2.0f, 0.75f, 3.0f, 0.0f, 1.0f},
  };
  const std::string csv = "0.5,,-1.25,2, NaN ,3,0,1\n,,,,,,,\n+0.5,1,-1.25,2,0.75,3e0,0,1\n";
  const auto r = runCli("predict --model " + q(modelData("gbt/d12_t8_missing.json")) + " --input " + q(writeTmp("missing.csv", csv)));
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto got = lines(r.out);
  REQUIRE(got.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", forest->predict(rows[i]));
    CHECK(got[i] == buf);
  }
}

TEST_CASE("cli predict: bad input gives exit codes and messages", "[cli][bad-input]") {
  const std::string forest = q(modelData("gbt/d2_t10.json"));
  const std::string mlp = q(modelData("mlp/tanh_scaled.json"));
  SECTION("wrong column count") {
    auto r = runCli("predict --model " + forest + " --input " + q(writeTmp("short.csv", "1,2,3,4,5,6,7,8\n1,2,3,4,5,6,7\n")));
    CHECK(r.code == 1);
    CHECK_THAT(r.err, Catch::Contains("short.csv:2: expected 8 values, got 7"));
  }
  SECTION("non-numeric field after the first line") {
    auto r = runCli("predict --model " + forest + " --input " + q(writeTmp("abc.csv", "1,2,3,4,5,6,7,8\n1,abc,3,4,5,6,7,8\n")));
    CHECK(r.code == 1);
    CHECK_THAT(r.err, Catch::Contains("abc.csv:2: field 2: 'abc' is not a number"));
  }
  SECTION("missing value fed to an MLP") {
    auto r = runCli("predict --model " + mlp + " --input " + q(writeTmp("mlpnan.csv", "1,2,3,4\n1,nan,3,4\n")));
    CHECK(r.code == 1);
    CHECK_THAT(r.err, Catch::Contains("mlpnan.csv:2: field 2 is missing"));
  }
  SECTION("broken model files") {
    const std::string text = eemc_test::readFile(modelData("gbt/d2_t10.json"));
    auto r = runCli("predict --model " + q(writeTmp("trunc.json", text.substr(0, text.size() / 2))) + " --input " + q(modelData("gbt/rows.csv")));
    CHECK(r.code == 1);
    CHECK_THAT(r.err, Catch::Contains("trunc.json: parse error"));
    r = runCli("predict --model " + q(writeTmp("other.json", "{\"hello\": 1}")) + " --input " + q(modelData("gbt/rows.csv")));
    CHECK(r.code == 1);
    CHECK_THAT(r.err, Catch::Contains("other.json: neither an XGBoost JSON model"));
    r = runCli("predict --model /nonexistent/m.json --input " + q(modelData("gbt/rows.csv")));
    CHECK(r.code == 1);
    CHECK_THAT(r.err, Catch::Contains("/nonexistent/m.json: cannot open"));
    r = runCli("predict --model " + forest + " --input /nonexistent/x.csv");
    CHECK(r.code == 1);
    CHECK_THAT(r.err, Catch::Contains("/nonexistent/x.csv"));
  }
  SECTION("a huge declared width is refused before anything is sized by it") {
    auto m = nlohmann::json::parse(eemc_test::readFile(modelData("gbt/d2_t10.json")));
    m["learner"]["learner_model_param"]["num_feature"] = "1073741823";
    auto r = runCli("predict --model " + q(writeTmp("wide.json", m.dump())) + " --input " + q(modelData("gbt/rows.csv")));
    CHECK(r.code == 1);
    CHECK_THAT(r.err, Catch::Contains("at most 4096 features are supported, got 1073741823"));
  }
  SECTION("usage errors") {
    auto r = runCli("predict --model " + forest);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains("predict needs --input X.csv"));
    r = runCli("predict --model " + forest + " --input x.csv --frobnicate");
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains("unknown option --frobnicate"));
    CHECK(r.out.empty());
  }
}
#endif
