// A loaded model is immutable: many threads evaluating one forest / MLP / bundle get exactly the
// single-threaded results. Run under the TSan build (-DEEMC_SANITIZE=thread) this also checks for races.
#include <catch2/catch.hpp>

#include <atomic>
#include <thread>
#include <vector>

#include <eemc/io/gradient_boosted_forest_json.hpp>
#include <eemc/io/mlp_json.hpp>
#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/gradient_boosted_forest.hpp>
#include <eemc/models/mlp.hpp>
#include <eemc/models/model_bundle.hpp>

#include "support/models_test_util.hpp"

using namespace eemc;
using eemc_test::modelData;

namespace {
constexpr int kThreads = 8;
constexpr int kRepeats = 3;

template <class Fn>
std::size_t runThreads(Fn fn) {
  std::atomic<std::size_t> mismatches{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) threads.emplace_back([&, t] { mismatches += fn(t); });
  for (auto& th : threads) th.join();
  return mismatches.load();
}
}  // namespace

TEST_CASE("threads: one forest evaluated from many threads", "[threads][gbt]") {
  auto forest = eemc::loadGradientBoostedForest(modelData("gbt/d6_t30_base.json"));
  REQUIRE(forest.ok());
  std::vector<std::vector<float>> rows;
  for (const auto& r : eemc_test::readCsv(modelData("gbt/rows.csv")).rows) rows.push_back(eemc_test::toFloats(r));
  std::vector<float> flat, single;
  for (const auto& r : rows) {
    flat.insert(flat.end(), r.begin(), r.end());
    single.push_back(forest->predict(r));
  }
  const auto& f = *forest;
  const std::size_t bad = runThreads([&](int t) {
    std::size_t m = 0;
    std::vector<float> batch(rows.size());
    for (int k = 0; k < kRepeats; ++k) {
      // Threads start at different rows so they hit different nodes at the same time.
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const std::size_t j = (i + static_cast<std::size_t>(t) * 97) % rows.size();
        m += f.predict(rows[j]) != single[j];
      }
      if (!f.predictBatch(flat, batch).ok()) ++m;
      for (std::size_t i = 0; i < rows.size(); ++i) m += batch[i] != single[i];
    }
    return m;
  });
  CHECK(bad == 0);
}

TEST_CASE("threads: one MLP, one workspace per thread", "[threads][mlp]") {
  auto mlp = eemc::loadMlp(modelData("mlp/decoder_relu.json"));
  REQUIRE(mlp.ok());
  const auto inputs = eemc_test::readCsv(modelData("mlp/decoder_relu.inputs.csv")).rows;
  std::vector<std::vector<double>> single;
  auto ws0 = mlp->makeWorkspace();
  for (const auto& in : inputs) {
    std::vector<double> out(mlp->outputSize());
    REQUIRE(mlp->predict(in, out, ws0).ok());
    single.push_back(out);
  }
  const auto& m = *mlp;
  const std::size_t bad = runThreads([&](int t) {
    auto ws = m.makeWorkspace();
    std::vector<double> out(m.outputSize());
    std::size_t n = 0;
    for (int k = 0; k < kRepeats; ++k) {
      for (std::size_t i = 0; i < inputs.size(); ++i) {
        const std::size_t j = (i + static_cast<std::size_t>(t) * 31) % inputs.size();
        if (!m.predict(inputs[j], out, ws).ok() || out != single[j]) ++n;
      }
    }
    return n;
  });
  CHECK(bad == 0);
}

TEST_CASE("threads: one bundle classifying and generating from many threads", "[threads][bundle]") {
  auto bundle = eemc::loadModelBundle(modelData("bundle/eemc-models.json"));
  REQUIRE(bundle.ok());
  const auto raw = eemc_test::readCsv(modelData("bundle/classify_inputs.csv")).rows;
  std::vector<LmaFeatureVector> rows(raw.size());
  std::vector<Pad> pads;
  for (std::size_t r = 0; r < raw.size(); ++r) {
    for (std::size_t i = 0; i < kLmaFeatureCount; ++i) rows[r][i] = static_cast<float>(raw[r][i]);
    pads.push_back(bundle->classify(rows[r]));
  }
  std::vector<LmaFeatureVector> generated(kEmotionLabels.size());
  auto ws0 = bundle->makeGeneratorWorkspace();
  for (std::size_t l = 0; l < kEmotionLabels.size(); ++l) REQUIRE(bundle->generate(kEmotionLabels[l].pad, generated[l], ws0).ok());
  const auto& b = *bundle;
  const std::size_t bad = runThreads([&](int) {
    auto ws = b.makeGeneratorWorkspace();
    std::size_t n = 0;
    for (int k = 0; k < 20; ++k) {
      for (std::size_t r = 0; r < rows.size(); ++r) n += !(b.classify(rows[r]) == pads[r]);
      for (std::size_t l = 0; l < kEmotionLabels.size(); ++l) {
        LmaFeatureVector out;
        if (!b.generate(kEmotionLabels[l].pad, out, ws).ok() || out != generated[l]) ++n;
      }
    }
    return n;
  });
  CHECK(bad == 0);
}
