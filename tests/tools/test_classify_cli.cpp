// eemc classify with the shipped bundle. The shipped models are trained on every labelled clip, so
// these clips were seen in training: this checks the wiring (extractor -> context -> forests ->
// clip-final rule -> label), not generalisation, which models/REPORT.md measures on held-out clips.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/model_bundle.hpp>

#include "support/shared_data.hpp"

using eemc::test::runCommand;

TEST_CASE("Shipped bundle loads with its generator and context classifier", "[classify][bundle]") {
  auto b = eemc::loadModelBundle(std::string(EEMC_SOURCE_DIR) + "/models/eemc-models.json");
  INFO((b.ok() ? std::string() : b.error().message));
  REQUIRE(b.ok());
  CHECK(b->hasGenerator());
  CHECK(b->hasDirectForests());
  CHECK(b->classifierContextWindows() == 10);
}

TEST_CASE("CLI classify: clips of distinct labels land in their octant", "[classify][cli]") {
  struct Case {
    const char* clip;
    const char* display;
    int sign[3];
  };
  const Case cases[] = {
      {"dataset-1_walk_sad_001.bvh", "Sad", {-1, -1, -1}},       {"dataset-1_walk_angry_002.bvh", "Angry", {-1, 1, 1}},
      {"dataset-1_run_happy_001.bvh", "Happy", {1, 1, 1}},       {"dataset-2_walk_elderly_001.bvh", "Exhausted", {-1, -1, -1}},
      {"dataset-2_run_exhausted_001.bvh", "Tired", {1, -1, -1}}, {"dataset-2_walk_masculine_001.bvh", "Confident", {1, 1, 1}},
      {"dataset-2_walk_active_001.bvh", "Active", {1, 1, 1}},
  };
  for (const Case& c : cases) {
    std::string command = EEMC_CLI_PATH;  // appended, not chained (GCC 12 -Warray-bounds)
    command += " classify --json ";
    command += eemc::test::sharedClip(c.clip);
    const auto r = runCommand(command, false);
    INFO(c.clip << "\n" << r.output.substr(0, 400));
    REQUIRE(r.status == 0);
    const auto j = nlohmann::json::parse(r.output);
    for (int a = 0; a < 3; ++a) CHECK(j["pad"][a].get<double>() * c.sign[a] > 0.0);
    CHECK(j["display"] == c.display);
    CHECK(j["distance"].get<double>() < 0.3);
    CHECK(j["windows"].get<std::size_t>() == j["live"].size());
    CHECK(j["live"].back().size() == 4);
  }
}

TEST_CASE("CLI classify: missing models or a bad clip give one clear line", "[classify][cli][errors]") {
  const std::string clip = eemc::test::sharedClip("dataset-1_walk_sad_001.bvh");
  const auto noModels = runCommand(std::string(EEMC_CLI_PATH) + " classify --models /nonexistent " + clip);
  CHECK(noModels.status == 1);
  CHECK_THAT(noModels.output, Catch::StartsWith("eemc: error: /nonexistent: cannot open"));
  const auto noFile = runCommand(std::string(EEMC_CLI_PATH) + " classify /nonexistent.bvh");
  CHECK(noFile.status == 1);
  CHECK_THAT(noFile.output, Catch::Contains("/nonexistent.bvh: cannot open file"));
  const auto usage = runCommand(std::string(EEMC_CLI_PATH) + " classify");
  CHECK(usage.status == 2);
}

TEST_CASE("CLI classify: the bundled procedural walk reads Neutral", "[classify][cli]") {
  // A newcomer's first clip (the demo without data): it must not read as an emotion unedited.
  const std::string clip = eemc::test::tmpPath("classify_sample_walk.bvh");
  std::string write = EEMC_CLI_PATH, classify = EEMC_CLI_PATH;  // appended, not chained (GCC 12 -Warray-bounds)
  write += " sample-walk -o ";
  write += clip;
  classify += " classify --json ";
  classify += clip;
  REQUIRE(runCommand(write, false).status == 0);
  const auto r = runCommand(classify, false);
  INFO(r.output.substr(0, 400));
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.output);
  CHECK(j["display"] == "Neutral");
  CHECK(j["distance"].get<double>() < 0.35);
}

TEST_CASE("CLI classify --neutral: a clip read relative to a character's neutral walk", "[classify][cli][calibration]") {
  // The actors' sad walk, calibrated to the same actor's neutral walk: still Sad, and the neutral walk
  // calibrated to itself reads exactly the Neutral label.
  const std::string sad = eemc::test::sharedClip("dataset-1_walk_sad_001.bvh"), neutral = eemc::test::sharedClip("dataset-1_walk_normal_001.bvh");
  const auto self = runCommand(std::string(EEMC_CLI_PATH) + " classify --json --neutral " + neutral + " " + neutral, false);
  INFO(self.output.substr(0, 400));
  REQUIRE(self.status == 0);
  const auto s = nlohmann::json::parse(self.output);
  CHECK(s["display"] == "Neutral");
  CHECK(s["distance"].get<double>() < 1e-6);
  REQUIRE(s["calibration"]["offset"].size() == 3);
  const auto r = runCommand(std::string(EEMC_CLI_PATH) + " classify --json --neutral " + neutral + " " + sad, false);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.output);
  CHECK(j["display"] == "Sad");
  CHECK(j["calibration"]["neutral"] == neutral);
  const auto text = runCommand(std::string(EEMC_CLI_PATH) + " classify --neutral " + neutral + " " + sad, false);
  CHECK_THAT(text.output, Catch::Contains("calibrated to " + neutral));
  // A neutral file that does not load is named.
  const auto missing = runCommand(std::string(EEMC_CLI_PATH) + " classify --neutral /nonexistent.bvh " + sad);
  CHECK(missing.status == 1);
  CHECK_THAT(missing.output, Catch::Contains("/nonexistent.bvh"));
}
