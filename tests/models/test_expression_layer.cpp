// The expression layer: PAD -> label weights, and what the shipped layer does to a captured walk (its
// file: test_io_expression_layer_json.cpp (the learner and the rig: test_expression_learning.cpp,
// test_expression_rig.cpp).
#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/edit/expression_rig.hpp>
#include <eemc/models/expression_layer.hpp>
#include <eemc/offline/clip_restyler.hpp>
#include <eemc/offline/expression_cues.hpp>
#include <eemc/offline/expression_learning.hpp>
#include <eemc/offline/motion_quality.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/labels.hpp"
#include "support/shared_data.hpp"
#include "support/shipped_models.hpp"
#include "support/test_rigs.hpp"

using namespace eemc;

namespace {

const ExpressionLayer& shippedLayer() {
  REQUIRE(test::shippedModels()->hasExpressionLayer());
  return test::shippedModels()->expressionLayer();
}

}  // namespace

TEST_CASE("Expression layer: PAD -> label weights sum to the weight given; a preset is mostly its own label", "[expression]") {
  const ExpressionLayer& layer = shippedLayer();
  ExpressionMix mix;
  layer.addTo(mix, findEmotionPreset("Sad")->pad, 0.7);
  CHECK(mix.total() == Approx(0.7));
  CHECK(mix.weight[test::labelIndex("sad")] > 0.9 * 0.7);
  mix.clear();
  layer.addTo(mix, Pad{1.0f, -1.0f, 1.0f}, 1.0);  // far from every label
  CHECK(mix.total() == Approx(1.0));
  // Tempo: the sad actor walks at 40 % of the neutral speed, 60 % of the cadence.
  mix.clear();
  layer.addTo(mix, findEmotionPreset("Sad")->pad, 1.0);
  const TempoSuggestion t = layer.tempo(mix);
  CHECK(t.speedScale < 0.6);
  CHECK(t.playbackRate < 0.8);
  mix.clear();
  CHECK(layer.tempo(mix).playbackRate == 1.0);
}

TEST_CASE("Expression layer: the blend carries each cue at the strength of the actors who show it", "[expression]") {
  // Two actors of one emotion: the first stoops and shortens its steps, the second does neither and
  // widens its stance.
  std::array<ExpressionStyle, kLabelCount> styles{};
  const std::size_t first = test::labelIndex("tired"), second = test::labelIndex("tired_2"), other = test::labelIndex("happy");
  const auto upper = static_cast<std::size_t>(ExpressionSegment::kUpperTrunk), head = static_cast<std::size_t>(ExpressionSegment::kHead);
  styles[first].present = styles[second].present = styles[other].present = true;
  styles[first].swing[upper][0] = Vec3(0.5, 0.0, 0.0);
  styles[first].swing[upper][1] = Vec3(0.1, 0.0, 0.0);
  styles[first].stepLengthRatio = 0.8;
  styles[second].stanceWidth = 0.1;
  styles[first].swing[head][0] = Vec3(0.4, 0.0, 0.0);  // the two disagree on the head: a mean
  styles[second].swing[head][0] = Vec3(-0.4, 0.0, 0.0);
  styles[other].swing[upper][0] = Vec3(-0.2, 0.0, 0.0);
  auto layer = ExpressionLayer::fromStyles(styles);
  REQUIRE(layer.ok());
  auto blended = [&](std::initializer_list<std::pair<std::size_t, double>> weights) {
    ExpressionMix mix;
    for (auto [l, w] : weights) mix.weight[l] = w;
    BlendedExpression b;
    layer->blend(mix, b);
    return b;
  };
  const std::size_t neutral = test::labelIndex("neutral");
  // Two labels' shares of a cue changed by a and b (sizes), at weights wa and wb: weight^4 (size + floor).
  const double floor = 1e-3;
  auto mean2 = [&](double wa, double a, double wb, double b) {
    const double sa = std::pow(wa, 4) * (std::abs(a) + floor), sb = std::pow(wb, 4) * (std::abs(b) + floor);
    return (sa * a + sb * b) / (sa + sb);
  };
  const double shorter = std::log(0.8);
  // Half each: the stoop, its stride modulation, the shorter step and the wider stance all nearly at
  // full strength, not halved; the head's opposite changes cancel.
  BlendedExpression half = blended({{first, 0.5}, {second, 0.5}});
  CHECK(half.weight == Approx(1.0));
  CHECK(half.swing[upper][0].x == Approx(mean2(0.5, 0.5, 0.5, 0.0)));
  CHECK(half.swing[upper][0].x > 0.49);
  CHECK(half.swing[upper][1].x == Approx(mean2(0.5, 0.1, 0.5, 0.0)));
  CHECK(half.stanceWidth == Approx(mean2(0.5, 0.0, 0.5, 0.1)));
  CHECK(half.stanceWidth > 0.098);
  CHECK(half.tempo.stepLengthScale == Approx(std::exp(mean2(0.5, shorter, 0.5, 0.0))));
  CHECK(half.swing[head][0].x == Approx(0.0).margin(1e-12));
  // The neutral label fades the whole change; one label alone is that label times its weight.
  BlendedExpression faded = blended({{first, 0.3}, {second, 0.3}, {neutral, 0.4}});
  CHECK(faded.weight == Approx(1.0));
  CHECK(faded.swing[upper][0].x == Approx(0.6 * mean2(0.3, 0.5, 0.3, 0.0)));
  CHECK(faded.tempo.stepLengthScale == Approx(std::exp(0.6 * mean2(0.3, shorter, 0.3, 0.0))));
  BlendedExpression alone = blended({{first, 0.7}, {neutral, 0.3}});
  CHECK(alone.swing[upper][0].x == Approx(0.7 * 0.5));
  CHECK(alone.stanceWidth == 0.0);
  // Opposite changes of one cue are weighed by their size: 0.5 with weight 0.5 against -0.2 with 0.5.
  BlendedExpression opposed = blended({{first, 0.5}, {other, 0.5}});
  CHECK(opposed.swing[upper][0].x == Approx(mean2(0.5, 0.5, 0.5, -0.2)));
  CHECK(opposed.swing[upper][0].x > 0.5 * (0.5 - 0.2));  // more than the plain mean
  // A label with a small share (a narrow kernel's neighbour) hardly pulls a cue, however large its
  // change: the share goes with the weight's fourth power.
  BlendedExpression narrow = blended({{second, 0.94}, {first, 0.06}});
  CHECK(narrow.swing[head][0].x == Approx(mean2(0.94, -0.4, 0.06, 0.4)));
  CHECK(narrow.swing[head][0].x < -0.399);
  // Continuous as a weight goes to 0, even where the other label leaves the cue exactly unchanged.
  double previous = 0.0;
  for (double w : {0.5, 0.1, 0.01, 1e-3, 0.0}) {
    INFO("the stooping label's weight " << w);
    const BlendedExpression fading = blended({{first, w}, {second, 1.0 - w}});
    const double stoop = fading.swing[upper][0].x;
    if (w < 0.5) CHECK(stoop < previous);
    if (w <= 1e-3) CHECK(stoop < 1e-6);
    previous = stoop;
  }
  // Nothing but neutral: no change.
  BlendedExpression none = blended({{neutral, 1.0}});
  CHECK(none.weight == Approx(1.0));
  CHECK(none.swing[upper][0].x == 0.0);
  CHECK(none.tempo.playbackRate == 1.0);
}

TEST_CASE("Expression layer: a narrow kernel gives each actor style's label its own style", "[expression]") {
  const ExpressionLayer& layer = shippedLayer();
  const Pad tired = findEmotionLabel("tired")->pad, tired2 = findEmotionLabel("tired_2")->pad;
  ExpressionMix wide, narrow;
  layer.addTo(wide, tired, 1.0);  // the file's width blends the two tired actors
  layer.addTo(narrow, tired, 1.0, 0.03);
  CHECK(wide.weight[test::labelIndex("tired")] < 0.6);
  CHECK(wide.weight[test::labelIndex("tired_2")] > 0.3);
  CHECK(narrow.total() == Approx(1.0));
  CHECK(narrow.weight[test::labelIndex("tired")] > 0.9);
  narrow.clear();
  layer.addTo(narrow, tired2, 1.0, 0.03);
  CHECK(narrow.weight[test::labelIndex("tired_2")] > 0.9);
  // The controller takes the width as a setting, validated.
  const BvhClip clip = makeSampleWalk();
  for (double bad : {-1.0, 0.001, 3.0, std::nan("")}) {
    ControllerSettings s;
    s.expression.kernelWidth = bad;
    const auto c = EmotionController<Skeleton>::create(clip.skeleton, test::shippedModels(), s);
    REQUIRE_FALSE(c.ok());
    CHECK(c.error().message.find("expression.kernelWidth") != std::string::npos);
  }
  ControllerSettings s;
  s.expression.kernelWidth = 0.03;
  CHECK(EmotionController<Skeleton>::create(clip.skeleton, test::shippedModels(), s).ok());
}

TEST_CASE("Expression layer in the edit: Tired stoops and drops the head like the actor; rules only barely do", "[expression][shared]") {
  const BvhClip clip = readBvhFile(test::sharedClip("dataset-1_walk_normal_001.bvh")).value();
  const ExpressionCues in = measureExpressionCues(clip).value();
  ControllerSettings rulesOnly;
  rulesOnly.expression.enabled = false;
  const auto layered = restyleClip(clip, test::shippedModels(), findEmotionPreset("Tired")->pad).value();
  const auto rules = restyleClip(clip, test::shippedModels(), findEmotionPreset("Tired")->pad, rulesOnly).value();
  const ExpressionCues withLayer = measureExpressionCues(layered.clip).value(), withRules = measureExpressionCues(rules.clip).value();
  const auto upper = static_cast<std::size_t>(ExpressionCue::kUpperTrunkLean), head = static_cast<std::size_t>(ExpressionCue::kHeadLean);
  INFO("upper-trunk lean: input " << in[upper] << ", layer " << withLayer[upper] << ", rules " << withRules[upper]);
  INFO("head lean: input " << in[head] << ", layer " << withLayer[head] << ", rules " << withRules[head]);
  CHECK(withLayer[upper] - in[upper] > 8.0);
  CHECK(withLayer[head] - in[head] > 10.0);
  CHECK(std::abs(withRules[upper] - in[upper]) < 3.0);
  // Root path and feet stay the game's.
  const ArtifactMeasures m = measureArtifacts(clip, layered.clip).value();
  CHECK(m.rootPath <= 0.01);
  CHECK(m.footSlide <= 1.10 * m.footSlideInput);
}

TEST_CASE("Expression layer in the edit: the rules straighten the layer's bent elbows only as far as rulesReachBack lets them",
          "[expression][shared]") {
  // Every actor style bends the elbows more than the neutral walk; the rules reach for the wrists along
  // the arm. With no reach back the edit keeps the layer's bend, with all of it the arms may straighten
  // to the input's reach.
  const BvhClip clip = readBvhFile(test::sharedClip("dataset-1_walk_normal_001.bvh")).value();
  constexpr auto elbow = static_cast<std::size_t>(ExpressionCue::kElbowFlexion);
  auto elbowFlexion = [&](const char* emotion, double rulesShare, double reachBack) {
    ControllerSettings s;
    s.expression.rulesShare = rulesShare;
    s.expression.rulesReachBack = reachBack;
    const auto r = restyleClip(clip, test::shippedModels(), findEmotionPreset(emotion)->pad, s).value();
    return measureExpressionCues(r.clip).value()[elbow];
  };
  for (const char* emotion : {"Happy", "Confident", "Angry"}) {
    const double layerAlone = elbowFlexion(emotion, 0.0, 0.0);
    const double none = elbowFlexion(emotion, 0.25, 0.0), shipped = elbowFlexion(emotion, 0.25, ControllerSettings{}.expression.rulesReachBack),
                 all = elbowFlexion(emotion, 0.25, 1.0);
    INFO(emotion << ": elbow flexion, layer alone " << layerAlone << ", with the rules and reach back 0 / shipped / 1: " << none << " / " << shipped
                 << " / " << all << " deg");
    CHECK(none >= layerAlone - 1.0);
    CHECK(none >= shipped - 0.5);
    CHECK(shipped >= all - 0.5);
    CHECK(none > all + 2.0);  // the bound is what keeps the bend
  }
}
