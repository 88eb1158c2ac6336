// Emotion labels and presets (docs/method.md, Emotion labels), and the nearest-label rule.
#include <catch2/catch.hpp>

#include <algorithm>
#include <set>
#include <string>

#include <eemc/models/emotion_labels.hpp>

using namespace eemc;

TEST_CASE("label table: 14 unique keys, PAD inside [-1, 1]", "[labels]") {
  std::set<std::string_view> keys;
  for (const auto& l : kEmotionLabels) {
    keys.insert(l.key);
    CHECK(isValidPad(l.pad));
    CHECK_FALSE(l.display.empty());
  }
  CHECK(keys.size() == 14);
  REQUIRE(findEmotionLabel("tired_2") != nullptr);
  CHECK(findEmotionLabel("tired_2")->display == "Tired");
  CHECK(findEmotionLabel("tired_2")->pad == Pad{0.10f, -0.75f, -0.25f});
  CHECK(findEmotionLabel("angry")->pad == Pad{-0.50f, 0.80f, 0.90f});
  CHECK(findEmotionLabel("exhausted")->sourceStyles == "1-old, 2-elderly");
  CHECK(findEmotionLabel("Happy") == nullptr);  // keys are exact
}

TEST_CASE("presets: case-insensitive lookup, Tired and Exhausted are one preset", "[labels]") {
  auto tired = findEmotionPreset("tired");
  auto exhausted = findEmotionPreset("  EXHAUSTED ");
  REQUIRE(tired.ok());
  REQUIRE(exhausted.ok());
  CHECK(tired->pad == Pad{0.1f, -0.75f, -0.25f});
  CHECK(exhausted->pad == tired->pad);
  CHECK(findEmotionPreset("Afraid")->pad == Pad{-0.6f, 0.7f, -0.8f});
  CHECK(findEmotionPreset("nEuTrAl")->pad == Pad{0.05f, -0.05f, 0.0f});
  auto bad = findEmotionPreset("furious");
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().code == ErrorCode::kNotFound);
  CHECK_THAT(bad.error().message, Catch::Contains("furious") && Catch::Contains("Confident"));
  // Every preset lands on a label with the same display name (Exhausted's preset is the Tired one).
  for (const auto& p : kEmotionPresets) {
    const auto n = nearestEmotionLabel(p.pad);
    const std::string_view want = p.name == "Exhausted" ? "Tired" : p.name;
    CHECK(n.label->display == want);
    CHECK(n.distance < 1e-6);
  }
}

TEST_CASE("nearest label by Euclidean distance in PAD", "[labels]") {
  auto n = nearestEmotionLabel({0.72f, 0.46f, 0.13f});  // between happy (0.8,.5,.15) and happy_2 (.6,.4,.1)
  CHECK(n.label->key == "happy");
  CHECK(n.distance == Approx(padDistance({0.72f, 0.46f, 0.13f}, {0.8f, 0.5f, 0.15f})));
  CHECK(nearestEmotionLabel({0.65f, 0.42f, 0.1f}).label->key == "happy_2");
  CHECK(nearestEmotionLabel({-1, 1, 1}).label->key == "angry");
  CHECK(nearestEmotionLabel({-1, 1, -1}).label->key == "afraid");
  CHECK(nearestEmotionLabel({0, -1, -0.2f}).label->key == "tired_2");
  CHECK(padDistance({0, 0, 0}, {0.3f, 0.4f, 0}) == Approx(0.5).epsilon(1e-7));
  CHECK_FALSE(isValidPad({1.5f, 0, 0}));
}

TEST_CASE("label margin: how much nearer the nearest emotion is than the next", "[labels]") {
  // Between happy and happy_2 (one display name): the margin is to the next emotion, not to the twin.
  const Pad between{0.7f, 0.45f, 0.125f};
  const NearestLabel n = nearestEmotionLabel(between);
  double next = 1e9;
  for (const EmotionLabel& l : kEmotionLabels)
    if (l.display != n.label->display) next = std::min(next, padDistance(between, l.pad));
  CHECK(labelMargin(between) == Approx(next - n.distance));
  CHECK(labelMargin(between) > 0.1);
  // Where the nearest emotion changes, walking from angry to afraid, the margin is zero; it never goes below.
  const Pad angry = findEmotionLabel("angry")->pad, afraid = findEmotionLabel("afraid")->pad;
  auto at = [&](double t) {
    return Pad{static_cast<float>(angry.p + t * (afraid.p - angry.p)), static_cast<float>(angry.a + t * (afraid.a - angry.a)),
               static_cast<float>(angry.d + t * (afraid.d - angry.d))};
  };
  double lo = 0.0, hi = 1.0;  // nearest is Angry at lo, not at hi
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (nearestEmotionLabel(at(mid)).label->display == "Angry" ? lo : hi) = mid;
  }
  CHECK(labelMargin(at(lo)) == Approx(0.0).margin(1e-5));
  CHECK(labelMargin(at(0.0)) > 0.3);
  for (const EmotionLabel& l : kEmotionLabels) CHECK(labelMargin(l.pad) >= 0.0);
}
