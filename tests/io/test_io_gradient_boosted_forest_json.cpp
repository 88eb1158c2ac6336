// Reading XGBoost JSON dumps (io/gradient_boosted_forest_json.hpp): each bad file gives a clear error
// naming the file and the field, never a crash or a hang.
#include <catch2/catch.hpp>

#include <string>

#include <eemc/io/gradient_boosted_forest_json.hpp>
#include <eemc/models/gradient_boosted_forest.hpp>

#include "support/models_test_util.hpp"

using eemc::ErrorCode;
using Json = nlohmann::json;

namespace {

const Json& goodForest() {
  static const Json j = Json::parse(eemc_test::readFile(eemc_test::modelData("gbt/d2_t10.json")));
  return j;
}
Json& tree(Json& m, int i) { return m["learner"]["gradient_booster"]["model"]["trees"][i]; }

eemc::Error forestError(const std::string& text) {
  auto r = eemc::parseGradientBoostedForest(text, "bad.json");
  REQUIRE_FALSE(r.ok());
  return r.error();
}
eemc::Error forestError(const Json& j) { return forestError(j.dump()); }

using Catch::Contains;

}  // namespace

TEST_CASE("bad forest: the unmodified fixture loads (control)", "[gbt][bad-input]") {
  CHECK(eemc::parseGradientBoostedForest(goodForest().dump(), "bad.json").ok());
}

TEST_CASE("bad forest: truncated JSON", "[gbt][bad-input]") {
  const std::string text = goodForest().dump();
  for (std::size_t cut : {std::size_t{0}, std::size_t{1}, text.size() / 3, text.size() - 1}) {
    auto e = forestError(text.substr(0, cut));
    CHECK(e.code == ErrorCode::kParseError);
    CHECK_THAT(e.message, Contains("bad.json: ") && Contains("parse error"));
  }
  CHECK_THAT(forestError(text.substr(0, text.find(':') + 1)).message, Contains("unexpected end of input"));
}

TEST_CASE("bad forest: wrong types", "[gbt][bad-input]") {
  Json m = goodForest();
  m["learner"]["learner_model_param"]["num_feature"] = Json::array({8});
  CHECK_THAT(forestError(m).message, Contains("bad.json: learner.learner_model_param.num_feature: expected an integer, got array"));
  m = goodForest();
  tree(m, 2)["left_children"][1] = "3";
  CHECK_THAT(forestError(m).message, Contains("learner.gradient_booster.model.trees[2].left_children[1]: expected an integer, got string"));
  m = goodForest();
  tree(m, 0)["split_conditions"] = 0.5;
  CHECK_THAT(forestError(m).message, Contains("trees[0].split_conditions: expected an array, got number"));
  m = goodForest();
  m["learner"]["objective"]["name"] = 7;
  CHECK_THAT(forestError(m).message, Contains("learner.objective.name: expected a string, got number"));
  m = goodForest();
  m["learner"]["learner_model_param"]["base_score"] = "half";
  CHECK_THAT(forestError(m).message, Contains("learner.learner_model_param.base_score: expected a number, got \"half\""));
  m = goodForest();
  tree(m, 0)["split_conditions"][3] = 1e39;  // a double, but no float32
  CHECK_THAT(forestError(m).message, Contains("trees[0].split_conditions[3]: value 1e+39 does not fit a float32"));
  CHECK_THAT(forestError(std::string("[1,2,3]")).message, Contains("expected an object, got array"));
  m = goodForest();
  tree(m, 1)["left_children"].erase(0);
  CHECK_THAT(forestError(m).message, Contains("trees[1].left_children: has 6 entries, tree_param.num_nodes says 7"));
  m = goodForest();
  m["learner"].erase("gradient_booster");
  CHECK_THAT(forestError(m).message, Contains("learner.gradient_booster: missing"));
}

TEST_CASE("bad forest: child index out of range", "[gbt][bad-input]") {
  Json m = goodForest();
  tree(m, 3)["left_children"][1] = 99;
  auto e = forestError(m);
  CHECK(e.code == ErrorCode::kValidationError);
  CHECK_THAT(e.message,
             Contains("bad.json: learner.gradient_booster.model.trees[3].left_children[1]: child index 99 out of range (tree has 7 nodes)"));
  m = goodForest();
  tree(m, 0)["right_children"][0] = -5;
  CHECK_THAT(forestError(m).message, Contains("trees[0].right_children[0]: child index -5 out of range"));
}

TEST_CASE("bad forest: a cycle, a shared subtree, an unreachable node", "[gbt][bad-input]") {
  Json m = goodForest();
  tree(m, 4)["left_children"][2] = 0;  // node 2 points back at the root
  CHECK_THAT(forestError(m).message, Contains("trees[4].left_children[2]: node 0 is reached a second time (cycle"));
  m = goodForest();
  tree(m, 0)["right_children"][2] = tree(m, 0)["left_children"][1];  // two parents for one node
  CHECK_THAT(forestError(m).message, Contains("trees[0].right_children[2]: node 3 is reached a second time"));
  m = goodForest();
  auto& t = tree(m, 5);  // make node 1 a leaf: its children 3 and 4 become unreachable
  t["left_children"][1] = -1;
  t["right_children"][1] = -1;
  CHECK_THAT(forestError(m).message, Contains("trees[5]: node 3 is not reachable from the root (2 unreachable nodes, tree_param.num_deleted is 0)"));
  t["tree_param"]["num_deleted"] = "2";  // XGBoost keeps pruned nodes in the arrays and counts them
  CHECK(eemc::parseGradientBoostedForest(m.dump(), "bad.json").ok());
  m = goodForest();
  tree(m, 0)["right_children"][0] = -1;  // half a leaf
  CHECK_THAT(forestError(m).message, Contains("trees[0].right_children[0]"));
}

TEST_CASE("bad forest: feature index out of range", "[gbt][bad-input]") {
  Json m = goodForest();
  tree(m, 6)["split_indices"][0] = 8;
  CHECK_THAT(forestError(m).message, Contains("trees[6].split_indices[0]: feature index 8 out of range (model has 8 features)"));
  m = goodForest();
  m["learner"]["learner_model_param"]["num_feature"] = "0";
  CHECK_THAT(forestError(m).message, Contains("num_feature: must be positive"));
}

TEST_CASE("bad forest: unknown or non-identity objective", "[gbt][bad-input]") {
  for (const char* obj : {"binary:logistic", "reg:logistic", "count:poisson", "multi:softprob", "made:up"}) {
    Json m = goodForest();
    m["learner"]["objective"]["name"] = obj;
    auto e = forestError(m);
    CHECK(e.code == ErrorCode::kUnsupported);
    CHECK_THAT(e.message, Contains("learner.objective.name: unsupported objective '" + std::string(obj) + "'"));
  }
}

TEST_CASE("bad forest: categorical splits are rejected", "[gbt][bad-input]") {
  Json m = goodForest();
  tree(m, 1)["split_type"][0] = 1;
  auto e = forestError(m);
  CHECK(e.code == ErrorCode::kUnsupported);
  CHECK_THAT(e.message, Contains("trees[1].split_type[0]: categorical split"));
  m = goodForest();
  tree(m, 2)["categories_nodes"] = Json::array({0});
  tree(m, 2)["categories"] = Json::array({1, 3});
  CHECK_THAT(forestError(m).message, Contains("trees[2].categories_nodes: categorical splits are not supported"));
}

TEST_CASE("bad forest: multi-output and other boosters are rejected clearly", "[gbt][bad-input]") {
  Json m = goodForest();
  m["learner"]["learner_model_param"]["num_target"] = "3";
  CHECK_THAT(forestError(m).message, Contains("num_target: 3 targets: multi-target models are not supported"));
  m = goodForest();
  m["learner"]["learner_model_param"]["base_score"] = "[5E-1,5E-1]";
  CHECK_THAT(forestError(m).message, Contains("base_score: one base score per target"));
  m = goodForest();
  m["learner"]["gradient_booster"]["model"]["tree_info"][4] = 1;
  CHECK_THAT(forestError(m).message, Contains("tree_info[4]: tree belongs to output group 1"));
  m = goodForest();
  m["learner"]["gradient_booster"]["name"] = "dart";
  CHECK_THAT(forestError(m).message, Contains("learner.gradient_booster.name: unsupported booster 'dart'"));
  m = goodForest();
  m["learner"]["gradient_booster"]["model"]["gbtree_model_param"]["num_trees"] = "11";
  CHECK_THAT(forestError(m).message, Contains("num_trees: says 11 trees, the model has 10"));
}

TEST_CASE("bad forest: huge declared sizes and deep nesting fail fast", "[gbt][bad-input]") {
  Json m = goodForest();
  tree(m, 0)["tree_param"]["num_nodes"] = "524288";
  CHECK_THAT(forestError(m).message, Contains("trees[0].left_children: has 7 entries, tree_param.num_nodes says 524288"));
  tree(m, 0)["tree_param"]["num_nodes"] = "524289";
  CHECK_THAT(forestError(m).message, Contains("num_nodes: must be in [1, 2^19], got 524289"));
  tree(m, 0)["tree_param"]["num_nodes"] = "999999999999";
  CHECK_THAT(forestError(m).message, Contains("num_nodes: must be in [1, 2^19]"));
  m = goodForest();
  m["learner"]["learner_model_param"]["num_feature"] = "4097";
  CHECK_THAT(forestError(m).message, Contains("num_feature: at most 4096 features are supported, got 4097"));
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  CHECK_THAT(forestError(deep).message, Contains("nested deeper than 64 levels"));
  auto missing = eemc::loadGradientBoostedForest("/nonexistent/dir/p.json");
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.error().code == ErrorCode::kIoError);
  CHECK_THAT(missing.error().message, Contains("/nonexistent/dir/p.json"));
}
