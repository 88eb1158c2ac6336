// The expression layer's JSON file (io/expression_layer_json.hpp): the writer's output reads back, and
// every malformed file is an error naming the file and the field.
#include <string>

#include <catch2/catch.hpp>

#include <eemc/io/expression_layer_json.hpp>
#include <eemc/models/expression_layer.hpp>

#include "support/labels.hpp"
#include "support/shipped_models.hpp"

using namespace eemc;

namespace {

std::string validLayerText() {
  std::array<ExpressionStyle, kLabelCount> styles{};
  ExpressionStyle& sad = styles[test::labelIndex("sad")];
  sad.present = true;
  sad.clips = 2;
  sad.swing[static_cast<std::size_t>(ExpressionSegment::kUpperTrunk)][0] = Vec3(0.2, 0.0, 0.0);
  sad.pelvisHeight = {0.01, 0.0, 0.002, 0.0, 0.0};
  sad.cadenceRatio = 0.6;
  sad.speedRatio = 0.4;
  sad.stepLengthRatio = 0.66;
  const NeutralPace pace{true, 90.0, 112.0, 1.2, 1.6};
  return eemc::expressionLayerToJson(ExpressionLayer::fromStyles(styles, ExpressionLayer::kDefaultKernelWidth, "layer", pace).value());
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("Expression layer: the shipped layer has every labelled style and survives a round trip", "[expression]") {
  REQUIRE(test::shippedModels()->hasExpressionLayer());
  const ExpressionLayer& layer = test::shippedModels()->expressionLayer();
  for (std::size_t l = 0; l < kLabelCount; ++l) {
    INFO(kEmotionLabels[l].key);
    CHECK(layer.style(l).present == (kEmotionLabels[l].key != "neutral"));
  }
  auto again = eemc::parseExpressionLayer(expressionLayerToJson(layer), "round trip");
  REQUIRE(again.ok());
  for (std::size_t l = 0; l < kLabelCount; ++l)
    for (std::size_t s = 0; s < kExpressionSegmentCount; ++s)
      for (std::size_t t = 0; t < kPhaseTerms; ++t) CHECK(glm::length(again->style(l).swing[s][t] - layer.style(l).swing[s][t]) < 1e-5);
  const NeutralPace &a = again->neutralPace(), &b = layer.neutralPace();
  REQUIRE(b.present);  // learned from the neutral walks, straight and turning
  CHECK(a.present);
  CHECK(a.cadenceLow == Approx(b.cadenceLow).epsilon(1e-5));
  CHECK(a.cadenceHigh == Approx(b.cadenceHigh).epsilon(1e-5));
  CHECK(a.speedLow == Approx(b.speedLow).epsilon(1e-5));
  CHECK(a.speedHigh == Approx(b.speedHigh).epsilon(1e-5));
  CHECK(b.cadenceLow < b.cadenceHigh);
  CHECK(b.speedLow < b.speedHigh);
}

TEST_CASE("Expression layer: a file without a neutral pace still reads, and suggests the ratios alone", "[expression]") {
  const std::string good = validLayerText();
  const auto from = good.find(",\n  \"neutral_pace\"");
  REQUIRE(from != std::string::npos);
  const std::string older = good.substr(0, from) + "\n}\n";
  auto layer = eemc::parseExpressionLayer(older, "older.json");
  REQUIRE(layer.ok());
  CHECK_FALSE(layer->neutralPace().present);
  auto current = eemc::parseExpressionLayer(good, "good.json");
  REQUIRE(current.ok());
  CHECK(current->neutralPace().present);
  CHECK(current->neutralPace().cadenceHigh == 112.0);
}

TEST_CASE("Expression layer: every malformed file is an error naming the field", "[expression][errors]") {
  const std::string good = validLayerText();
  REQUIRE(eemc::parseExpressionLayer(good, "good.json").ok());
  struct Case {
    std::string text, expect;
  };
  const Case cases[] = {
      {replaced(good, "\"eemc-expression\"", "\"eemc-mlp\""), "format"},
      {replaced(good, "\"format_version\": 1", "\"format_version\": 2"), "format_version"},
      {replaced(good, "\"sad\":", "\"gloomy\":"), "styles.gloomy"},
      {replaced(good, "\"sad\":", "\"neutral\":"), "neutral is the reference"},
      {replaced(good, "\"kernel_width\": 0.2", "\"kernel_width\": 0"), "kernel_width"},
      {replaced(good, "\"cadence_ratio\": 0.6", "\"cadence_ratio\": 0"), "styles.sad.cadence_ratio"},
      {replaced(good, "\"speed_ratio\": 0.4", "\"speed_ratio\": \"fast\""), "styles.sad.speed_ratio"},
      {replaced(good, "\"pelvis_height\": [0.01, 0, 0.002, 0, 0]", "\"pelvis_height\": [0.01, 0]"), "styles.sad.pelvis_height"},
      {replaced(good, "\"pelvis_height\": [0.01, 0, 0.002, 0, 0]", "\"pelvis_height\": [9, 0, 0, 0, 0]"), "styles.sad.pelvis_height[0]"},
      {replaced(good, "\"upper_trunk\": [[0.2, 0, 0]", "\"upper_trunk\": [[3, 0, 0]"), "styles.sad.swing.upper_trunk[0]"},
      {replaced(good, "\"upper_trunk\": [[0.2, 0, 0]", "\"upper_trunk\": [[0.2, 0]"), "styles.sad.swing.upper_trunk[0]"},
      {replaced(good, "\"head\": [", "\"skull\": ["), "styles.sad.swing"},
      {replaced(good, "\"lower_trunk\", \"upper_trunk\"", "\"upper_trunk\", \"lower_trunk\""), "segments"},
      {replaced(good, "\"clips\": 2", "\"clips\": -3"), "styles.sad.clips"},
      {replaced(good, "\"cadence\": [90, 112]", "\"cadence\": [112, 90]"), "neutral_pace.cadence"},
      {replaced(good, "\"cadence\": [90, 112]", "\"cadence\": [0, 112]"), "neutral_pace.cadence"},
      {replaced(good, "\"speed\": [1.2, 1.6]", "\"speed\": [1.2]"), "neutral_pace.speed"},
      {replaced(good, "\"speed\": [1.2, 1.6]", "\"speed\": [1.2, \"fast\"]"), "neutral_pace.speed[1]"},
      {replaced(good, "\"speed\": [1.2, 1.6]", "\"pace\": [1.2, 1.6]"), "neutral_pace"},
      {good.substr(0, good.size() / 2), "good.json"},
  };
  for (const Case& c : cases) {
    auto r = eemc::parseExpressionLayer(c.text, "good.json");
    INFO(c.expect);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().message.find("good.json") != std::string::npos);
    CHECK(r.error().message.find(c.expect) != std::string::npos);
  }
}
