// The gait recogniser: which clips train it, the windows it reads, the networks it accepts, and the
// shipped one's readings of walks it never saw and of the actors' clips it learned from.
#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include <eemc/io/mlp_json.hpp>
#include <eemc/offline/gait_recogniser.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "../support/constant_mlp.hpp"
#include "../support/shared_data.hpp"

using namespace eemc;

TEST_CASE("Gait recogniser: every emotional take trains it, neutral walks only on odd takes", "[recogniser]") {
  const std::size_t neutral = *recogniserClassOf("Neutral"), sad = *recogniserClassOf("Sad");
  CHECK(isRecogniserTrainingClip("dataset-2_walk_normal_001", neutral));
  CHECK_FALSE(isRecogniserTrainingClip("dataset-2_walk_normal_002", neutral));
  CHECK_FALSE(isRecogniserTrainingClip("dataset-2_walk-turn-left_normal_034", neutral));
  CHECK(isRecogniserTrainingClip("dataset-1_walk_sad_002", sad));
  CHECK_FALSE(isRecogniserTrainingClip("no_take_number_x", neutral));
  CHECK_FALSE(isRecogniserTrainingClip("ends_with_underscore_", neutral));
  CHECK(recogniserClassOf("Tired") == std::size_t{3});
  CHECK_FALSE(recogniserClassOf("Proud"));
  CHECK_FALSE(recogniserClassOf("Exhausted"));
}

TEST_CASE("Gait recogniser: windows of a walk, or the whole clip when it is short", "[recogniser]") {
  SampleWalkOptions o;
  o.seconds = 6.0;
  const auto track = measureExpressionCueTrack(makeSampleWalk(o)).value();
  const auto windows = recogniserWindows(track);
  const auto length = static_cast<std::size_t>(std::lround(kRecogniserWindowSeconds / track.frameTime));
  REQUIRE(windows.size() >= 3);
  for (const auto& w : windows) {
    CHECK(w[1] - w[0] == length);
    CHECK(w[1] <= track.frames.size());
  }
  // Whole-clip cues are the summary over every frame.
  const ExpressionCues whole = summariseExpressionCues(track, 0, track.frames.size());
  const ExpressionCues measured = measureExpressionCues(makeSampleWalk(o)).value();
  for (std::size_t i = 0; i < kExpressionCueCount; ++i) CHECK(whole[i] == Approx(measured[i]));

  o.seconds = 1.0;
  const auto shortTrack = measureExpressionCueTrack(makeSampleWalk(o)).value();
  const auto one = recogniserWindows(shortTrack);
  REQUIRE(one.size() == 1);
  CHECK(one[0][0] == 0);
  CHECK(one[0][1] == shortTrack.frames.size());
}

TEST_CASE("Gait recogniser: a network of the wrong shape is refused, a constant one reads its bias", "[recogniser]") {
  auto wrongIn = parseMlp(test::constantMlp(kExpressionCueCount + 1, kRecogniserClassCount, std::vector<double>(kRecogniserClassCount, 0.0)));
  REQUIRE(wrongIn.ok());
  auto refused = GaitRecogniser::fromMlp(std::move(wrongIn).value(), "bad.json");
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().message.find("bad.json") != std::string::npos);
  CHECK(refused.error().message.find("19 inputs") != std::string::npos);
  auto wrongOut = parseMlp(test::constantMlp(kExpressionCueCount, 3, {0.0, 0.0, 0.0}));
  REQUIRE(wrongOut.ok());
  CHECK_FALSE(GaitRecogniser::fromMlp(std::move(wrongOut).value()).ok());

  std::vector<double> bias(kRecogniserClassCount, 0.0);
  bias[4] = std::log(4.0);  // Afraid four times as likely as each other class
  auto constant = parseMlp(test::constantMlp(kExpressionCueCount, kRecogniserClassCount, bias));
  REQUIRE(constant.ok());
  const GaitRecogniser r = GaitRecogniser::fromMlp(std::move(constant).value()).value();
  SampleWalkOptions o;
  o.seconds = 4.0;
  const RecognisedEmotion read = r.recognise(makeSampleWalk(o), ExpressionCues{}).value();
  CHECK(read.best == 4);
  CHECK(read.windows >= 1);
  CHECK(read.probability[4] == Approx(4.0 / 10.0));
  double sum = 0.0;
  for (double p : read.probability) sum += p;
  CHECK(sum == Approx(1.0));
}

// The shipped recogniser on clips of the shared data, against the neutral reference of dataset 2's
// odd-take neutral walks (as evaluate-edits builds it).
TEST_CASE("Gait recogniser: the shipped one reads unseen neutral walks as Neutral and the actors' clips as trained", "[recogniser][data]") {
  auto mlp = loadMlp(std::string(EEMC_SOURCE_DIR) + "/models/recogniser.json");
  INFO((mlp.ok() ? std::string() : mlp.error().message));
  REQUIRE(mlp.ok());
  const GaitRecogniser r = GaitRecogniser::fromMlp(std::move(mlp).value()).value();
  ExpressionCues reference{};
  int windows = 0;
  for (int take = 1; take <= 23; take += 2) {
    char name[64];
    std::snprintf(name, sizeof name, "dataset-2_walk_normal_%03d.bvh", take);
    const auto track = measureExpressionCueTrack(test::readSharedClip(name)).value();
    for (const auto& w : recogniserWindows(track)) {
      const ExpressionCues c = summariseExpressionCues(track, w[0], w[1]);
      for (std::size_t i = 0; i < kExpressionCueCount; ++i) reference[i] += c[i];
      ++windows;
    }
  }
  REQUIRE(windows > 0);
  for (double& v : reference) v /= windows;
  int neutral = 0, walks = 0;
  for (int take = 2; take <= 24; take += 2) {
    char name[64];
    std::snprintf(name, sizeof name, "dataset-2_walk_normal_%03d.bvh", take);
    neutral += r.recognise(test::readSharedClip(name), reference).value().best == 0;
    ++walks;
  }
  CHECK(neutral >= walks - 2);
  // A trained clip of another actor style, read through the C++ features as the trainer read them.
  CHECK(r.recognise(test::readSharedClip("dataset-2_walk_exhausted_004.bvh"), reference).value().best == *recogniserClassOf("Tired"));
  CHECK(r.recognise(test::readSharedClip("dataset-2_walk_youthful_003.bvh"), reference).value().best == *recogniserClassOf("Happy"));
}
