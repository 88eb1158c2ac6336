// The expression layer: its file (loader, validator, writer), PAD -> label weights, tempo, the learner
// on constructed statistics, the rig's segment directions on two rigs, and what the shipped layer does
// to a captured walk.
#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include <eemc/bvh.hpp>
#include <eemc/clip_restyler.hpp>
#include <eemc/expression_cues.hpp>
#include <eemc/expression_layer.hpp>
#include <eemc/expression_learning.hpp>
#include <eemc/expression_rig.hpp>
#include <eemc/motion_quality.hpp>
#include <eemc/sample_motion.hpp>

#include "support/shared_data.hpp"
#include "support/shipped_models.hpp"
#include "support/test_rigs.hpp"

using namespace eemc;

namespace {

std::size_t labelIndex(std::string_view key) {
  const std::optional<std::size_t> l = emotionLabelIndex(key);
  REQUIRE(l);
  return *l;
}

const ExpressionLayer& shippedLayer() {
  REQUIRE(test::shippedModels()->hasExpressionLayer());
  return test::shippedModels()->expressionLayer();
}

std::string validLayerText() {
  std::array<ExpressionStyle, kLabelCount> styles{};
  ExpressionStyle& sad = styles[labelIndex("sad")];
  sad.present = true;
  sad.clips = 2;
  sad.swing[static_cast<std::size_t>(ExpressionSegment::kUpperTrunk)][0] = Vec3(0.2, 0.0, 0.0);
  sad.pelvisHeight = {0.01, 0.0, 0.002, 0.0, 0.0};
  sad.cadenceRatio = 0.6;
  sad.speedRatio = 0.4;
  sad.stepLengthRatio = 0.66;
  return ExpressionLayer::fromStyles(styles).value().toJson();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("Expression layer: the shipped layer has every labelled style and survives a round trip", "[expression]") {
  const ExpressionLayer& layer = shippedLayer();
  for (std::size_t l = 0; l < kLabelCount; ++l) {
    INFO(kEmotionLabels[l].key);
    CHECK(layer.style(l).present == (kEmotionLabels[l].key != "neutral"));
  }
  auto again = ExpressionLayer::parse(layer.toJson(), "round trip");
  REQUIRE(again.ok());
  for (std::size_t l = 0; l < kLabelCount; ++l)
    for (std::size_t s = 0; s < kExpressionSegmentCount; ++s)
      for (std::size_t t = 0; t < kPhaseTerms; ++t)
        CHECK(glm::length(again->style(l).swing[s][t] - layer.style(l).swing[s][t]) < 1e-5);
}

TEST_CASE("Expression layer: every malformed file is an error naming the field", "[expression][errors]") {
  const std::string good = validLayerText();
  REQUIRE(ExpressionLayer::parse(good, "good.json").ok());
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
      {good.substr(0, good.size() / 2), "good.json"},
  };
  for (const Case& c : cases) {
    auto r = ExpressionLayer::parse(c.text, "good.json");
    INFO(c.expect);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().message.find("good.json") != std::string::npos);
    CHECK(r.error().message.find(c.expect) != std::string::npos);
  }
}

TEST_CASE("Expression layer: PAD -> label weights sum to the weight given; a preset is mostly its own label", "[expression]") {
  const ExpressionLayer& layer = shippedLayer();
  ExpressionMix mix;
  layer.addTo(mix, findEmotionPreset("Sad")->pad, 0.7);
  CHECK(mix.total() == Approx(0.7));
  CHECK(mix.weight[labelIndex("sad")] > 0.9 * 0.7);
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

TEST_CASE("Expression layer: a narrow kernel gives each actor style's label its own style", "[expression]") {
  const ExpressionLayer& layer = shippedLayer();
  const Pad tired = findEmotionLabel("tired")->pad, tired2 = findEmotionLabel("tired_2")->pad;
  ExpressionMix wide, narrow;
  layer.addTo(wide, tired, 1.0);  // the file's width blends the two tired actors
  layer.addTo(narrow, tired, 1.0, 0.03);
  CHECK(wide.weight[labelIndex("tired")] < 0.6);
  CHECK(wide.weight[labelIndex("tired_2")] > 0.3);
  CHECK(narrow.total() == Approx(1.0));
  CHECK(narrow.weight[labelIndex("tired")] > 0.9);
  narrow.clear();
  layer.addTo(narrow, tired2, 1.0, 0.03);
  CHECK(narrow.weight[labelIndex("tired_2")] > 0.9);
  // The controller takes the width as a setting, validated.
  const BvhClip clip = makeSampleWalk();
  for (double bad : {-1.0, 0.001, 3.0, std::nan("")}) {
    ControllerSettings s;
    s.expressionKernelWidth = bad;
    const auto c = EmotionController<Skeleton>::create(clip.skeleton, test::shippedModels(), s);
    REQUIRE_FALSE(c.ok());
    CHECK(c.error().message.find("expressionKernelWidth") != std::string::npos);
  }
  ControllerSettings s;
  s.expressionKernelWidth = 0.03;
  CHECK(EmotionController<Skeleton>::create(clip.skeleton, test::shippedModels(), s).ok());
}

TEST_CASE("Expression layer: the learner recovers a known change from constructed statistics", "[expression]") {
  ClipExpressionStats neutral, style;
  const double angle = degToRad(12.0);
  for (std::size_t s = 0; s < kExpressionSegmentCount; ++s)
    for (std::size_t b = 0; b < static_cast<std::size_t>(kExpressionPhaseBins); ++b) {
      const double phase = (b + 0.5) / kExpressionPhaseBins;
      const double wobble = 0.1 * std::sin(2.0 * kPi * phase);  // the neutral walk's own sway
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
  const std::vector<LabelledClipStats> clips = {{"n", labelIndex("neutral"), 1, neutral}, {"s", labelIndex("sad"), 1, style}};
  ExpressionFitReport report;
  auto layer = learnExpressionLayer(clips, &report);
  REQUIRE(layer.ok());
  const ExpressionStyle& st = layer->style(labelIndex("sad"));
  REQUIRE(st.present);
  CHECK_FALSE(layer->style(labelIndex("angry")).present);  // no clips, no style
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
}

TEST_CASE("Expression layer: dataset clip names map to labels", "[expression]") {
  auto n = parseDatasetClipName("dataset-1_walk_not-confident_002");
  REQUIRE(n);
  CHECK(n->dataset == 1);
  CHECK(n->content == "walk");
  CHECK(n->style == "1-not-confident");
  CHECK(labelOfStyle(n->style) == labelIndex("afraid"));
  CHECK(labelOfStyle("2-elderly") == labelIndex("exhausted"));
  CHECK_FALSE(labelOfStyle("1-chimpira"));
  CHECK_FALSE(parseDatasetClipName("walk_sad_001"));
}

TEST_CASE("Expression rig: the same pose measures the same segment directions on a rig with other conventions", "[expression][rigs][shared]") {
  const BvhClip clip = readBvhFile(test::sharedClip("dataset-1_walk_normal_001.bvh")).value();
  const Skeleton& s = clip.skeleton;
  const test::RigConversion c = test::convertRig(s, Axis::kZ, 0.0254, 5);
  const auto a = ExpressionRig<Skeleton>::create(s).value();
  const auto b = ExpressionRig<test::TestRig>::create(c.rig).value();
  const int n = s.jointCount();
  std::vector<Vec3> pa(static_cast<std::size_t>(n)), pb(pa.size());
  std::vector<Quat> ra(pa.size()), rb(pa.size());
  HeadingFrame h;
  for (int f = 0; f < clip.frameCount; f += 17) {
    Pose pose = clip.pose(f);
    const Pose rigPose = test::toRig(c, pose);
    forwardKinematics(s, pose, pa, ra);
    forwardKinematics(c.rig, rigPose, pb, rb);
    PerRole<Vec3> roles{};
    canonicalRolePositions(s, pa, roles);
    followHeadingFrame(roles, h);
    std::array<Vec3, kExpressionSegmentCount> da{}, db{};
    a.measure(pa, ra, h, da);
    b.measure(pb, rb, h, db);
    // The head's end differs (Bandai's end site; the test rig has none), every other segment matches.
    for (std::size_t k = 0; k < kExpressionSegmentCount; ++k)
      if (k != static_cast<std::size_t>(ExpressionSegment::kHead)) CHECK(glm::length(da[k] - db[k]) < 1e-9);
    // The same sample moves both the same way.
    ExpressionSample x;
    x.swing[static_cast<std::size_t>(ExpressionSegment::kUpperTrunk)] = Vec3(0.3, 0.0, 0.0);
    x.swing[static_cast<std::size_t>(ExpressionSegment::kLeftForearm)] = Vec3(0.0, 0.4, 0.2);
    x.pelvisHeight = -0.04;
    Pose rigMoved = rigPose;
    a.apply(pose.translations, pose.rotations, pa, ra, h, x, 0.8);
    b.apply(rigMoved.translations, rigMoved.rotations, pb, rb, h, x, 0.8);
    const Pose back = test::fromRig(c, rigMoved);
    std::vector<Vec3> pc(pa.size());
    std::vector<Quat> rc(pa.size());
    forwardKinematics(s, back, pc, rc);
    std::vector<Vec3> fresh(pa.size());
    forwardKinematics(s, pose, fresh, rc);
    const int neck = s.roleJoint(Role::kNeck);
    for (int j = 0; j < n; ++j) {
      bool belowNeck = false;
      for (int k = s.parent(j); k >= 0; k = s.parent(k)) belowNeck |= k == neck;
      if (belowNeck) continue;
      CHECK(glm::length(pc[static_cast<std::size_t>(j)] - fresh[static_cast<std::size_t>(j)]) < 1e-6);
      CHECK(glm::length(fresh[static_cast<std::size_t>(j)] - pa[static_cast<std::size_t>(j)]) < 1e-6);  // the world arrays kept up
    }
  }
}

TEST_CASE("Expression layer in the edit: Tired stoops and drops the head like the actor; rules only barely do", "[expression][shared]") {
  const BvhClip clip = readBvhFile(test::sharedClip("dataset-1_walk_normal_001.bvh")).value();
  const ExpressionCues in = measureExpressionCues(clip).value();
  ControllerSettings rulesOnly;
  rulesOnly.expression = false;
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

TEST_CASE("Tempo: the restyle reports the suggestion, retimeClip plays the clip at it", "[expression][tempo]") {
  const BvhClip clip = makeSampleWalk();
  const auto r = restyleClip(clip, test::shippedModels(), findEmotionPreset("Sad")->pad).value();
  CHECK(r.tempo.playbackRate < 0.8);
  CHECK(r.tempo.speedScale < r.tempo.playbackRate);
  const BvhClip slow = retimeClip(clip, 0.5).value();
  CHECK(slow.frameCount == 2 * (clip.frameCount - 1) + 1);
  CHECK(slow.frameTime == clip.frameTime);
  for (int f = 0; f < clip.frameCount; f += 23) {
    const Pose a = clip.pose(f), b = slow.pose(2 * f);
    for (int j = 0; j < clip.skeleton.jointCount(); ++j) {
      CHECK(glm::length(a.translations[static_cast<std::size_t>(j)] - b.translations[static_cast<std::size_t>(j)]) < 1e-9);
      CHECK(std::abs(std::abs(glm::dot(a.rotations[static_cast<std::size_t>(j)], b.rotations[static_cast<std::size_t>(j)])) - 1.0) < 1e-9);
    }
  }
  CHECK_FALSE(retimeClip(clip, 0.0).ok());
  CHECK_FALSE(retimeClip(clip, std::nan("")).ok());
}
