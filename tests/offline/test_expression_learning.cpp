// Learning the expression layer: a known change recovered from constructed statistics, and the
// dataset's clip names mapped to labels.
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/offline/expression_learning.hpp>

#include "support/labels.hpp"

using namespace eemc;

TEST_CASE("Expression layer: the learner recovers a known change from constructed statistics", "[expression]") {
  ClipExpressionStats neutral, style;
  const double angle = degToRad(12.0);
  for (std::size_t s = 0; s < kExpressionSegmentCount; ++s)
    for (std::size_t b = 0; b < static_cast<std::size_t>(kExpressionPhaseBins); ++b) {
      const double phase = (b + 0.5) / kExpressionPhaseBins;
      const double wobble = 0.1 * std::sin(2.0 * kPi * phase);           // the neutral walk's own sway
      neutral.direction[s][b] = glm::normalize(Vec3(0.0, 1.0, wobble));  // sways in the plane the change turns in
      style.direction[s][b] = glm::angleAxis(angle, Vec3(1, 0, 0)) * neutral.direction[s][b];
    }
  for (int b = 0; b < kExpressionPhaseBins; ++b) {
    neutral.frames[static_cast<std::size_t>(b)] = style.frames[static_cast<std::size_t>(b)] = 3;
    neutral.pelvisHeight[static_cast<std::size_t>(b)] = 1.0;
    style.pelvisHeight[static_cast<std::size_t>(b)] = 0.95;
  }
  neutral.stanceWidth = 0.1;
  style.stanceWidth = 0.3;
  neutral.speed = 1.5;
  style.speed = 0.6;
  neutral.cadence = 110;
  style.cadence = 66;
  const std::vector<LabelledClipStats> clips = {{"n", test::labelIndex("neutral"), 1, neutral}, {"s", test::labelIndex("sad"), 1, style}};
  ExpressionFitReport report;
  auto layer = learnExpressionLayer(clips, &report);
  REQUIRE(layer.ok());
  const ExpressionStyle& st = layer->style(test::labelIndex("sad"));
  REQUIRE(st.present);
  CHECK_FALSE(layer->style(test::labelIndex("angry")).present);  // no clips, no style
  for (std::size_t s = 0; s < kExpressionSegmentCount; ++s) {
    CHECK(st.swing[s][0].x == Approx(angle).margin(0.01));  // a fixed rotation about X, whatever the phase
    CHECK(std::abs(st.swing[s][0].y) < 0.01);
    for (std::size_t t = 1; t < kPhaseTerms; ++t) CHECK(glm::length(st.swing[s][t]) < 0.01);
  }
  CHECK(st.pelvisHeight[0] == Approx(-0.05).margin(1e-9));
  CHECK(st.stanceWidth == Approx(0.2));
  CHECK(st.speedRatio == Approx(0.4));
  CHECK(st.cadenceRatio == Approx(0.6));
  CHECK(st.stepLengthRatio == Approx(0.4 / 0.6));
  REQUIRE(report.rows.size() == 1);
  CHECK(report.rows[0].meanSwingDegrees[0] == Approx(12.0).margin(0.5));
  // The neutral pace spans the neutral walk alone (the sad one is not neutral) ...
  const NeutralPace& pace = layer->neutralPace();
  REQUIRE(pace.present);
  CHECK(pace.cadenceLow == 110);
  CHECK(pace.cadenceHigh == 110);
  CHECK(pace.speedLow == 1.5);
  CHECK(pace.speedHigh == 1.5);
  // ... widened by the neutral walks of other paths, which change no style.
  ClipExpressionStats turning = neutral;
  turning.cadence = 95;
  turning.speed = 1.2;
  auto wider = learnExpressionLayer(clips, nullptr, {turning});
  REQUIRE(wider.ok());
  CHECK(wider->neutralPace().cadenceLow == 95);
  CHECK(wider->neutralPace().cadenceHigh == 110);
  CHECK(wider->neutralPace().speedLow == 1.2);
  CHECK(wider->neutralPace().speedHigh == 1.5);
  CHECK(wider->style(test::labelIndex("sad")).speedRatio == st.speedRatio);
}

TEST_CASE("Expression layer: dataset clip names map to labels", "[expression]") {
  auto n = parseDatasetClipName("dataset-1_walk_not-confident_002");
  REQUIRE(n);
  CHECK(n->dataset == 1);
  CHECK(n->content == "walk");
  CHECK(n->style == "1-not-confident");
  CHECK(labelOfStyle(n->style) == test::labelIndex("afraid"));
  CHECK(labelOfStyle("2-elderly") == test::labelIndex("exhausted"));
  CHECK_FALSE(labelOfStyle("1-chimpira"));
  CHECK_FALSE(parseDatasetClipName("walk_sad_001"));
}
