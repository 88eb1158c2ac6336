// GradientBoostedForest: parity with XGBoost's own predictions on the checked-in fixtures
// (tools/fixtures/make_parity_fixtures.py), and the evaluator's documented semantics.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <eemc/io/gradient_boosted_forest_json.hpp>
#include <eemc/models/gradient_boosted_forest.hpp>

#include "support/models_test_util.hpp"

using eemc::GradientBoostedForest;
using eemc_test::modelData;

namespace {

struct GbtFixture {
  std::vector<std::vector<float>> rows;
  eemc_test::Csv expected;
};

const GbtFixture& gbtFixture() {
  static const GbtFixture f = [] {
    GbtFixture g;
    for (const auto& r : eemc_test::readCsv(modelData("gbt/rows.csv")).rows) g.rows.push_back(eemc_test::toFloats(r));
    g.expected = eemc_test::readCsv(modelData("gbt/expected.csv"), true);
    return g;
  }();
  return f;
}

std::vector<float> expectedColumn(const std::string& name) {
  const auto& e = gbtFixture().expected;
  std::vector<float> out;
  for (std::size_t c = 0; c < e.header.size(); ++c) {
    if (e.header[c] != name) continue;
    for (const auto& r : e.rows) out.push_back(static_cast<float>(r[c]));
  }
  return out;
}

GradientBoostedForest loadForest(const std::string& file) {
  auto f = eemc::loadGradientBoostedForest(modelData("gbt/" + file));
  INFO((f.ok() ? std::string() : f.error().message));
  REQUIRE(f.ok());
  return std::move(f).value();
}

}  // namespace

TEST_CASE("gbt fixtures: every model matches XGBoost on every row", "[gbt][parity]") {
  const auto& fx = gbtFixture();
  REQUIRE(fx.rows.size() >= 1000);
  std::size_t nanRows = 0;
  for (const auto& r : fx.rows) {
    for (float v : r) {
      if (std::isnan(v)) {
        ++nanRows;
        break;
      }
    }
  }
  REQUIRE(nanRows >= 100);

  const std::vector<std::pair<std::string, std::string>> models = {
      {"d2_t10.json", "d2_t10"},
      {"d2_t500_missing.json", "d2_t500_missing"},
      {"d6_t30_base.json", "d6_t30_base"},
      {"d12_t8_missing.json", "d12_t8_missing"},
      {"rf_parallel3.json", "rf_parallel3"},
      {"absolute_error.json", "absolute_error"},
      {"pseudohuber.json", "pseudohuber"},
      // XGBoost >= 2.0 writes base_score as "[5E-1]": same model as d2_t10, so the same predictions.
      {"base_vector_d2_t10.json", "d2_t10"},
  };
  for (const auto& [file, column] : models) {
    SECTION(file) {
      const auto forest = loadForest(file);
      const auto want = expectedColumn(column);
      REQUIRE(want.size() == fx.rows.size());
      REQUIRE(forest.featureCount() == 8);
      double maxErr = 0;
      std::size_t exact = 0;
      for (std::size_t i = 0; i < fx.rows.size(); ++i) {
        const float got = forest.predict(fx.rows[i]);
        const double err = eemc_test::parityError(got, want[i]);
        maxErr = std::max(maxErr, err);
        if (got == want[i]) ++exact;
        if (err > 1e-6) {
          INFO(file << " row " << i << ": eemc " << got << " xgboost " << want[i]);
          CHECK(err <= 1e-6);
        }
      }
      // The expectations were written with %.9g, which round-trips float32: equal evaluation order gives
      // bit-identical results, so demand them (a 1-ulp slip would mean we sum differently than XGBoost).
      INFO(file << ": max relative error " << maxErr << ", bit-exact rows " << exact << "/" << fx.rows.size());
      CHECK(exact == fx.rows.size());
    }
  }
}

TEST_CASE("gbt fixtures: model properties are read from the file", "[gbt]") {
  const auto d6 = loadForest("d6_t30_base.json");
  CHECK(d6.treeCount() == 30);
  CHECK(d6.baseScore() == -3.25f);
  CHECK(d6.maxDepth() == 6);
  CHECK(d6.objective() == "reg:squarederror");
  CHECK(d6.writerVersion() == std::vector<int>{1, 7, 4});
  const auto d12 = loadForest("d12_t8_missing.json");
  CHECK(d12.maxDepth() == 12);
  CHECK(d12.treeCount() == 8);
  CHECK(loadForest("d2_t500_missing.json").treeCount() == 500);
  CHECK(loadForest("rf_parallel3.json").treeCount() == 12);  // 4 rounds x num_parallel_tree 3
  CHECK(loadForest("absolute_error.json").objective() == "reg:absoluteerror");
  CHECK(loadForest("pseudohuber.json").baseScore() == 0.25f);
  CHECK(loadForest("base_vector_d2_t10.json").baseScore() == 0.5f);
}

TEST_CASE("gbt batch prediction equals row-by-row prediction", "[gbt]") {
  const auto forest = loadForest("d2_t500_missing.json");
  const auto& fx = gbtFixture();
  std::vector<float> flat;
  for (const auto& r : fx.rows) flat.insert(flat.end(), r.begin(), r.end());
  std::vector<float> out(fx.rows.size(), std::numeric_limits<float>::quiet_NaN());
  REQUIRE(forest.predictBatch(flat, out).ok());
  std::size_t same = 0;
  for (std::size_t i = 0; i < fx.rows.size(); ++i) same += out[i] == forest.predict(fx.rows[i]);
  CHECK(same == fx.rows.size());

  std::vector<float> wrong(fx.rows.size() + 1);
  auto status = forest.predictBatch(flat, wrong);
  REQUIRE_FALSE(status.ok());
  CHECK(status.error().code == eemc::ErrorCode::kInvalidArgument);
  CHECK_THAT(status.error().message, Catch::Contains("rows of 8 features"));
}

TEST_CASE("gbt semantics: x < threshold goes left, NaN follows default_left", "[gbt]") {
  // One split on feature 1 at 0.5: left leaf 10, right leaf 20; missing goes right (default_left 0).
  auto make = [](int defaultLeft, const char* base) {
    return std::string(R"({"learner":{"objective":{"name":"reg:squarederror"},
      "learner_model_param":{"base_score":")") +
           base + R"(","num_feature":"2","num_class":"0","num_target":"1"},
      "gradient_booster":{"name":"gbtree","model":{"gbtree_model_param":{"num_trees":"1"},"tree_info":[0],
      "trees":[{"tree_param":{"num_nodes":"3"},"left_children":[1,-1,-1],"right_children":[2,-1,-1],
      "split_indices":[1,0,0],"split_conditions":[0.5,10,20],"default_left":[)" +
           std::to_string(defaultLeft) + R"(,0,0],"split_type":[0,0,0]}]}}},"version":[1,7,4]})";
  };
  auto right = eemc::parseGradientBoostedForest(make(0, "0"), "t.json");
  REQUIRE(right.ok());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float below = std::nextafter(0.5f, 0.0f);
  CHECK(right->predict(std::vector<float>{0.0f, below}) == 10.0f);
  CHECK(right->predict(std::vector<float>{0.0f, 0.5f}) == 20.0f);  // equal is not less: right
  CHECK(right->predict(std::vector<float>{0.0f, nan}) == 20.0f);
  CHECK(right->predict(std::vector<float>{0.0f, -std::numeric_limits<float>::infinity()}) == 10.0f);
  CHECK(right->predict(std::vector<float>{0.0f, std::numeric_limits<float>::infinity()}) == 20.0f);
  auto left = eemc::parseGradientBoostedForest(make(1, "[1.5E0]"), "t.json");
  REQUIRE(left.ok());
  CHECK(left->predict(std::vector<float>{0.0f, nan}) == 11.5f);
  CHECK(left->predict(std::vector<float>{nan, 0.75f}) == 21.5f);  // NaN in an unused feature is harmless
}

TEST_CASE("gbt: XGBoost's float accumulation order matters on real models", "[gbt][parity]") {
  // Documents why predict() sums in float, tree by tree: the same leaves summed in double and rounded
  // once would disagree with XGBoost on some rows of the 500-tree model (see docs/model-format.md).
  const auto forest = loadForest("d2_t500_missing.json");
  const auto want = expectedColumn("d2_t500_missing");
  const auto& fx = gbtFixture();
  // Recompute each row's leaves through single-tree models parsed from the same file.
  const std::string text = eemc_test::readFile(modelData("gbt/d2_t500_missing.json"));
  auto json = nlohmann::json::parse(text);
  auto& trees = json["learner"]["gradient_booster"]["model"]["trees"];
  std::vector<GradientBoostedForest> single;
  for (const auto& t : trees) {
    nlohmann::json one = json;
    auto& m = one["learner"]["gradient_booster"]["model"];
    m["trees"] = nlohmann::json::array({t});
    m["tree_info"] = nlohmann::json::array({0});
    m["gbtree_model_param"]["num_trees"] = "1";
    one["learner"]["learner_model_param"]["base_score"] = "0";
    auto f = eemc::parseGradientBoostedForest(one.dump(), "one-tree");
    REQUIRE(f.ok());
    single.push_back(std::move(f).value());
  }
  std::size_t doubleMismatch = 0, floatMismatch = 0;
  for (std::size_t i = 0; i < fx.rows.size(); ++i) {
    double sumD = forest.baseScore();
    float sumF = forest.baseScore();
    for (const auto& s : single) {
      sumD += s.predict(fx.rows[i]);
      sumF += s.predict(fx.rows[i]);
    }
    doubleMismatch += static_cast<float>(sumD) != want[i];
    floatMismatch += sumF != want[i];
  }
  INFO("rows where double accumulation differs from XGBoost: " << doubleMismatch << "/" << fx.rows.size());
  CHECK(floatMismatch == 0);
  CHECK(doubleMismatch > 0);
}
