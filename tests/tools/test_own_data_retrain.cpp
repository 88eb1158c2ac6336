// The own-data retrain (tools/train/train_own.py, docs/training.md "Your own data") on its fixture:
// twelve procedural walks of three gaits (tools/fixtures/make_own_data_fixture.sh), ours and under no
// data licence, so this needs no shared data. It retrains every model with small search budgets, then
// reads new walks of the same gaits through the written pack in EmotionController and edits with it.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <eemc/emotion_controller.hpp>
#include <eemc/io/model_pack.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/shared_data.hpp"
#include "support/world_difference.hpp"

using namespace eemc;

namespace {

std::string trainOwn(const std::string& clips, const std::string& out, const std::string& extra = {}) {
  return "/usr/bin/python3 " + std::string(EEMC_SOURCE_DIR) + "/tools/train/train_own.py " + clips + " --out " + out + " --eemc " + EEMC_CLI_PATH +
         " " + extra;
}

// The fixture's gaits (make_own_data_fixture.sh), as takes it did not write: between its takes' values.
SampleWalkOptions gait(const std::string& name, double seconds) {
  SampleWalkOptions o;
  o.seconds = seconds;
  if (name == "tired") o.speed = 0.74, o.stepPeriod = 1.47, o.armSwing = 7.1, o.hipSwing = 15.2;
  if (name == "active") o.speed = 1.77, o.stepPeriod = 0.84, o.armSwing = 34.5, o.hipSwing = 30.6;
  if (name == "neutral") o.speed = 1.26, o.stepPeriod = 1.09, o.armSwing = 18.2, o.hipSwing = 23.8;
  return o;
}

struct Reading {
  Classification live;
  Pad clipFinal;
};

// Streams a whole clip through a controller on `models`; with a target, edits toward it first.
Reading readThroughController(const BvhClip& clip, const std::shared_ptr<const ModelBundle>& models) {
  auto ctl = EmotionController<Skeleton>::create(clip.skeleton, models);
  REQUIRE(ctl.ok());
  Pose in(clip.skeleton.jointCount()), out(clip.skeleton.jointCount());
  for (int f = 0; f < clip.frameCount; ++f) {
    clip.poseInto(f, in);
    REQUIRE(ctl->update(in, clip.frameTime, out).ok());
  }
  return {ctl->classify(), ctl->clipFinal()};
}

}  // namespace

TEST_CASE("Own-data retrain: the fixture's walks train a pack the controller reads and edits with", "[training][own-data]") {
  const std::string clips = test::tmpPath("own-data-fixture"), out = test::tmpPath("own-data-models");
  std::filesystem::remove_all(clips);
  std::filesystem::remove_all(out);
  const auto fixture = test::runCommand(std::string(EEMC_SOURCE_DIR) + "/tools/fixtures/make_own_data_fixture.sh " + EEMC_CLI_PATH + " " + clips);
  INFO(fixture.output);
  REQUIRE(fixture.status == 0);
  // Small budgets keep this to seconds; the pipeline is the default one.
  const auto run = test::runCommand(trainOwn(clips, out, "--search-iterations 1 --classifier-budget 150x4 --epochs 32"));
  INFO(run.output);
  REQUIRE(run.status == 0);

  // What it wrote: every model of the bundle, learned from these clips, and the map of staged names.
  std::ifstream manifestFile(out + "/eemc-models.json");
  REQUIRE(manifestFile);
  const auto manifest = nlohmann::json::parse(manifestFile);
  const std::string data = manifest["provenance"]["data"];
  CHECK_THAT(data, Catch::Contains("own clips labelled in") && Catch::Contains("labels.csv") && Catch::Contains("12 clips"));
  CHECK_THAT(data, !Catch::Contains("CC BY-NC"));
  std::ifstream metricsFile(out + "/metrics.json");
  REQUIRE(metricsFile);
  const auto metrics = nlohmann::json::parse(metricsFile);
  CHECK(metrics["data"]["clips"] == 12);
  CHECK(metrics["data"]["augmented_rows"].get<int>() > metrics["data"]["rows"].get<int>());
  CHECK(metrics["variants"]["clips"] == 12);
  // The expression layer learned the one named label with neutral walks to compare (the active walks
  // are labelled by PAD): the fixture's tired cadence is 1.10 / 1.45 of the neutral one.
  std::ifstream expressionFile(out + "/expression.json");
  REQUIRE(expressionFile);
  const auto expression = nlohmann::json::parse(expressionFile);
  REQUIRE(expression["styles"].contains("tired"));
  CHECK(expression["styles"].size() == 1);
  CHECK(expression["styles"]["tired"]["cadence_ratio"].get<double>() == Approx(1.10 / 1.45).margin(0.03));
  std::ifstream map(out + "/own-data-clips.csv");
  REQUIRE(map);
  std::string header, first;
  std::getline(map, header);
  std::getline(map, first);
  CHECK(first.rfind("dataset-1_walk_normal_001,walks/neutral_01.bvh,neutral,", 0) == 0);

  auto pack = loadModelPack(out + "/eemc-models.pack");
  INFO((pack.ok() ? std::string() : pack.error().message));
  REQUIRE(pack.ok());
  REQUIRE(pack->hasGenerator());
  REQUIRE(pack->hasExpressionLayer());
  const auto models = std::make_shared<const ModelBundle>(std::move(*pack));

  // New takes of the three gaits read as their labels through the pack, in the controller.
  const Reading neutral = readThroughController(makeSampleWalk(gait("neutral", 7.0)), models);
  const Reading tired = readThroughController(makeSampleWalk(gait("tired", 7.0)), models);
  const Reading active = readThroughController(makeSampleWalk(gait("active", 7.0)), models);
  for (const Reading* r : {&neutral, &tired, &active}) REQUIRE(r->live.status == ClassificationStatus::kFinished);
  CHECK(std::string(neutral.live.nearest.label->display) == "Neutral");
  CHECK(std::string(tired.live.nearest.label->display) == "Tired");
  CHECK(std::string(active.live.nearest.label->display) == "Active");
  CHECK(tired.clipFinal.a < neutral.clipFinal.a - 0.3);
  CHECK(active.clipFinal.a > neutral.clipFinal.a + 0.3);
  // The PAD label (+0.3 +0.75 +0.1) trained the classifier with its own PAD, not its nearest label's
  // (Active: +0.1 +0.6 +0.4).
  CHECK(active.clipFinal.p == Approx(0.3).margin(0.1));
  CHECK(active.clipFinal.a == Approx(0.75).margin(0.1));
  CHECK(active.clipFinal.d == Approx(0.1).margin(0.1));

  // Editing a neutral walk toward the learned label moves the pose and asks for the learned tempo.
  const BvhClip walk = makeSampleWalk(gait("neutral", 4.0));
  auto ctl = EmotionController<Skeleton>::create(walk.skeleton, models);
  REQUIRE(ctl.ok());
  Pose in(walk.skeleton.jointCount()), edited(walk.skeleton.jointCount());
  for (int f = 0; f < 40; ++f) {
    walk.poseInto(f, in);
    REQUIRE(ctl->update(in, walk.frameTime, edited).ok());
  }
  const Pad tiredPad = findEmotionLabel("tired")->pad;
  REQUIRE(ctl->setTargetPAD(tiredPad).ok());
  REQUIRE(ctl->finishSynthesis().ok());
  double moved = 0.0;
  for (int f = 40; f < walk.frameCount; ++f) {
    walk.poseInto(f, in);
    REQUIRE(ctl->update(in, walk.frameTime, edited).ok());
    moved = std::max(moved, test::maxWorldDifference(walk.skeleton, in, edited));
  }
  CHECK(ctl->lastFrame().edited);
  CHECK(moved > 0.01);  // metres
  // The tempo moves from 1 toward the learned ratio (the target's blend also weighs labels it learned
  // nothing for, which dilute it).
  const double learned = expression["styles"]["tired"]["cadence_ratio"].get<double>();
  CHECK(ctl->suggestedTempo().playbackRate < 0.95);
  CHECK(ctl->suggestedTempo().playbackRate > learned - 0.01);
}

TEST_CASE("Own-data retrain: a bad labels line stops it before training, naming the file and line", "[training][own-data][errors]") {
  const std::string clips = test::tmpPath("own-data-bad"), out = test::tmpPath("own-data-bad-models");
  std::filesystem::remove_all(clips);
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(clips + "/walks");
  for (const char* name : {"a", "b", "c", "d"}) {
    const auto w = test::runCommand(std::string(EEMC_CLI_PATH) + " sample-walk --seconds 2 -o " + clips + "/walks/" + name + ".bvh");
    REQUIRE(w.status == 0);
  }
  {
    std::ofstream notBvh(clips + "/walks/notes.bvh");
    notBvh << "walked on a Tuesday\n";
  }
  const std::string good = "file,label\nwalks/a.bvh,neutral\nwalks/b.bvh,Tired\nwalks/c.bvh,0.1,0.6,0.4\n";
  struct Case {
    std::string line, expected;
  };
  const Case cases[] = {
      {"walks/missing.bvh,happy", "labels.csv:5: walks/missing.bvh: no such file"},
      {"walks/d.bvh,Glum", "labels.csv:5: unknown label 'Glum'"},
      {"walks/d.bvh,0.1,high,0.2", "labels.csv:5: arousal 'high' is not a number"},
      {"walks/d.bvh,0.1,1.5,0.2", "labels.csv:5: arousal 1.5 is outside [-1, 1]"},
      {"walks/d.bvh,0.1,0.5", "labels.csv:5: expected file,label or file,P,A,D"},
      {"walks/d.bvh", "labels.csv:5: expected file,label or file,P,A,D (and optionally a content), got 1 field(s)"},
      {"walks/d.bvh,0.1,0.2,0.3,walk,extra", "labels.csv:5: expected file,label or file,P,A,D (and optionally a content), got 6 field(s)"},
      {"walks/d.bvh,sad,sideways", "labels.csv:5: content 'sideways' is not one of walk, turn, run, dash"},
      {"walks/a.bvh,sad", "labels.csv:5: walks/a.bvh is already labelled on line 2"},
      {"walks/notes.bvh,sad", "labels.csv:5: walks/notes.bvh: " + clips + "/walks/notes.bvh:1: expected HIERARCHY"},
  };
  for (const Case& c : cases) {
    {
      std::ofstream csv(clips + "/labels.csv");
      csv << good << c.line << "\n";
    }
    const auto run = test::runCommand(trainOwn(clips, out));
    INFO(c.line << "\n" << run.output);
    CHECK(run.status != 0);
    CHECK_THAT(run.output, Catch::Contains(clips + "/labels.csv") && Catch::Contains(c.expected));
    CHECK_THAT(run.output, !Catch::Contains("Traceback"));
    CHECK(!std::filesystem::exists(out + "/eemc-models.pack"));
  }
  // Too few clips, or no neutral walk to learn the expression against: refused by name.
  {
    std::ofstream csv(clips + "/labels.csv");
    csv << "walks/a.bvh,sad\nwalks/b.bvh,Tired\nwalks/c.bvh,0.1,0.6,0.4\nwalks/d.bvh,0.05,-0.05,0\n";
  }
  auto run = test::runCommand(trainOwn(clips, out));
  CHECK(run.status != 0);
  CHECK_THAT(run.output, Catch::Contains("labels.csv: no straight walk labelled neutral"));
  {
    std::ofstream csv(clips + "/labels.csv");
    csv << "walks/a.bvh,neutral\nwalks/b.bvh,Tired\n";
  }
  run = test::runCommand(trainOwn(clips, out));
  CHECK(run.status != 0);
  CHECK_THAT(run.output, Catch::Contains("labels.csv: 2 labelled clip(s)"));
  // A search needs a budget its smallest candidate fits.
  {
    std::ofstream csv(clips + "/labels.csv");
    csv << good << "walks/d.bvh,neutral\n";
  }
  run = test::runCommand(trainOwn(clips, out, "--classifier-budget 50x3"));
  CHECK(run.status != 0);
  CHECK_THAT(run.output, Catch::Contains("--classifier-budget 50x3 is below the search's smallest candidate"));
  // The good lines alone pass the check (the errors above are the bad line's, not the file's).
  {
    std::ofstream csv(clips + "/labels.csv");
    csv << good << "walks/d.bvh,neutral,walk   # a comment\n";
  }
  run = test::runCommand(trainOwn(clips, out, "--check"));
  INFO(run.output);
  CHECK(run.status == 0);
  CHECK_THAT(run.output, Catch::Contains("4 clips (1 labelled by PAD): 2 neutral, 1 tired, 1 active (by PAD)"));
  CHECK(!std::filesystem::exists(out + "/eemc-models.pack"));
}
