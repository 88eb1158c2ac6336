#include <fstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "shared_data.hpp"

using eemc::test::runCommand;

TEST_CASE("CLI info: text and JSON describe a Bandai clip", "[cli]") {
  const std::string clip = eemc::test::sharedClip("dataset-1_walk_normal_001.bvh");
  auto text = runCommand(std::string(EEMC_CLI_PATH) + " info " + clip);
  REQUIRE(text.status == 0);
  CHECK_THAT(text.output, Catch::Contains("frames:      195"));
  CHECK_THAT(text.output, Catch::Contains("all 15 found (bandai-namco names)"));
  CHECK_THAT(text.output, Catch::Contains("L = 0.8"));

  auto json = runCommand(std::string(EEMC_CLI_PATH) + " info --json " + clip, false);
  REQUIRE(json.status == 0);
  const auto j = nlohmann::json::parse(json.output);
  CHECK(j["frames"] == 195);
  CHECK(j["joints"].size() == 22);
  CHECK(j["roles"]["l_wrist"] == "Hand_L");
  CHECK(j["body_scale"].get<double>() > 0.7);
  CHECK(j["frame_time"].get<double>() == Approx(1.0 / 30).epsilon(1e-5));
}

TEST_CASE("CLI info: bad input exits non-zero with one line naming file and line", "[cli][errors]") {
  const std::string path = eemc::test::tmpPath("cli_bad.bvh");
  std::ofstream(path) << "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Qposition\n}\n";
  auto r = runCommand(std::string(EEMC_CLI_PATH) + " info " + path);
  CHECK(r.status == 1);
  CHECK(r.output == "eemc: error: " + path + ":5: unknown channel 'Qposition' in joint 'a'\n");
  auto usage = runCommand(std::string(EEMC_CLI_PATH) + " info");
  CHECK(usage.status == 2);
  auto unknown = runCommand(std::string(EEMC_CLI_PATH) + " frobnicate");
  CHECK(unknown.status == 2);
}

TEST_CASE("CLI sample-walk writes a clip that info reads", "[cli][sample]") {
  const std::string path = eemc::test::tmpPath("cli_sample.bvh");
  auto w = runCommand(std::string(EEMC_CLI_PATH) + " sample-walk --seconds 2 -o " + path);
  REQUIRE(w.status == 0);
  auto r = runCommand(std::string(EEMC_CLI_PATH) + " info --json " + path, false);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.output);
  CHECK(j["frames"] == 61);
  CHECK(j["role_convention"] == "bandai-namco");
}

TEST_CASE("CLI: generated pages name files in the source tree relative to it", "[cli]") {
  const std::string source = EEMC_SOURCE_DIR;
  CHECK(eemc::cli::pathForDocs(source + "/models/eemc-models.json") == "models/eemc-models.json");
  CHECK(eemc::cli::pathForDocs(source + "/models/../models/eemc-models.json") == "models/eemc-models.json");
  CHECK(eemc::cli::pathForDocs("/elsewhere/bundle/eemc-models.json") == "/elsewhere/bundle/eemc-models.json");
  CHECK(eemc::cli::pathForDocs(source + "/../outside.json") == source + "/../outside.json");
}
