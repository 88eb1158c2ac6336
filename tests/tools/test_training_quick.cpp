// The training pipeline end to end on a tiny subset (tools/train/train.py --quick): extract with our
// own `eemc features`, train, export, load the bundle in C++, check C++ predictions equal Python's,
// and classify a clip with the quick models.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <eemc/analysis/pad_estimate.hpp>
#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/model_bundle.hpp>

#include "support/shared_data.hpp"

using namespace eemc;

namespace {
std::vector<std::vector<double>> readCsv(const std::string& path) {
  std::ifstream in(path);
  INFO(path);
  REQUIRE(in);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}
}  // namespace

TEST_CASE("Training pipeline --quick: Python and C++ agree, classify works", "[training]") {
  const std::string out = test::tmpPath("quick-models");
  std::filesystem::remove_all(out);
  const std::string cmd = "/usr/bin/python3 " + std::string(EEMC_SOURCE_DIR) + "/tools/train/train.py --quick --eemc " + EEMC_CLI_PATH + " --data " +
                          test::sharedDataDir() + " --out " + out;
  const auto run = test::runCommand(cmd);
  INFO(run.output);
  REQUIRE(run.status == 0);

  auto bundle = eemc::loadModelBundle(out + "/eemc-models.json");
  REQUIRE(bundle.ok());
  REQUIRE(bundle->hasGenerator());
  REQUIRE(bundle->hasDirectForests());

  // Raw features -> C++ standardise + forests must equal Python's predictions on the same rows.
  const auto raw = readCsv(out + "/parity_inputs.csv");
  REQUIRE(bundle->classifierContextWindows() == 10);
  const auto context = readCsv(out + "/parity_context.csv");
  REQUIRE(context.size() == raw.size());
  const char* axes[3] = {"pleasure", "arousal", "dominance"};
  REQUIRE(raw.size() > 100);
  for (int a = 0; a < 3; ++a) {
    const auto expected = readCsv(out + "/parity_" + axes[a] + ".csv");
    REQUIRE(expected.size() == raw.size());
    double worst = 0.0;
    for (std::size_t r = 0; r < raw.size(); ++r) {
      LmaFeatureVector f{}, c{};
      for (std::size_t j = 0; j < kLmaFeatureCount; ++j) {
        f[j] = static_cast<float>(raw[r][j]);
        c[j] = static_cast<float>(context[r][j]);
      }
      const Pad p = bundle->classify(f, c);
      worst = std::max(worst, std::abs(p[a] - expected[r][0]) / std::max(1.0, std::abs(expected[r][0])));
    }
    INFO(axes[a] << " worst relative difference " << worst);
    CHECK(worst <= 1e-6);
  }
  // The clip-final rule (warm-up included) over the first n arousal predictions, against Python's.
  {
    const auto arousal = readCsv(out + "/parity_arousal.csv");
    const auto finals = readCsv(out + "/parity_clip_final.csv");
    REQUIRE(finals.size() >= 6);
    for (const auto& row : finals) {
      const auto n = static_cast<std::size_t>(row[0]);
      REQUIRE(n <= arousal.size());
      ClipFinalPad final;
      for (std::size_t r = 0; r < n; ++r) final.add(Pad{0.0f, static_cast<float>(arousal[r][0]), 0.0f});
      INFO(n << " predictions");
      CHECK(final.value().a == Approx(row[1]).margin(1e-6));
    }
  }
  // The decoder, through the bundle's MLP, against numpy.
  const auto latent = readCsv(out + "/parity_decoder_inputs.csv");
  const auto decoded = readCsv(out + "/parity_decoder.csv");
  REQUIRE(latent.size() == decoded.size());
  auto ws = bundle->decoder().makeWorkspace();
  std::vector<double> z(kLmaFeatureCount);
  for (std::size_t r = 0; r < latent.size(); ++r) {
    REQUIRE(bundle->decoder().predict(std::span<const double>(latent[r]), std::span<double>(z), ws).ok());
    for (std::size_t j = 0; j < kLmaFeatureCount; ++j) CHECK(z[j] == Approx(decoded[r][j]).epsilon(1e-6).margin(1e-7));
  }

  const auto classify = test::runCommand(
      std::string(EEMC_CLI_PATH) + " classify --json --models " + out + " " + test::sharedClip("dataset-1_walk_normal_001.bvh"), false);
  REQUIRE(classify.status == 0);
  const auto j = nlohmann::json::parse(classify.output);
  CHECK(j["pad"].size() == 3);
  CHECK(j["windows"].get<int>() == static_cast<int>(j["live"].size()));
  CHECK(j["windows"].get<int>() > 30);
  CHECK(!j["display"].get<std::string>().empty());
  CHECK(j["live_end"]["label_margin"].get<double>() >= 0.0);
  CHECK(j["live_end"]["sure"].is_boolean());

  std::ifstream metrics(out + "/metrics.json");
  REQUIRE(metrics);
  const auto m = nlohmann::json::parse(metrics);
  CHECK(m["mode"] == "quick");
  CHECK(m["data"]["skipped_unlabelled_clips"]["2-feminine"].get<int>() > 0);
  // Augmented rows: four variants of every training clip; the held-out check covers six variants.
  CHECK(m["data"]["augmentation"].size() == 4);
  CHECK(m["data"]["augmented_rows"].get<int>() > m["data"]["rows"].get<int>());
  CHECK(m["classifier"]["held_out_variants"].size() == 6);
  CHECK(m["classifier"]["live_reliability"]["readings"].get<int>() > 0);
  CHECK(m["variants"]["clips"].get<int>() == 20);
}
