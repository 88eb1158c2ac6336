// Model runtime benchmarks: GradientBoostedForest per row and per batch (same synthetic 300x8 model as
// the XGBoost C API benchmarks in bench/xgboost/), and the decoder-shaped MLP.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <eemc/analysis/feature_context.hpp>
#include <eemc/io/gradient_boosted_forest_json.hpp>
#include <eemc/io/mlp_json.hpp>
#include <eemc/io/model_bundle_json.hpp>
#include <eemc/io/model_pack.hpp>
#include <eemc/models/gradient_boosted_forest.hpp>
#include <eemc/models/mlp.hpp>
#include <eemc/offline/lma_clip_features.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "models_bench_model.hpp"

namespace {

const eemc::GradientBoostedForest* benchForest() {
  static const auto forest = [] {
    auto f = eemc::loadGradientBoostedForest(eemc_bench::synthModelPath());
    if (!f) {
      std::fprintf(stderr, "%s\n", f.error().message.c_str());
      return eemc::GradientBoostedForest();
    }
    return std::move(f).value();
  }();
  return forest.treeCount() ? &forest : nullptr;
}

void BM_GbtPredictRow_eemc(benchmark::State& state) {
  const auto* forest = benchForest();
  if (!forest) return state.SkipWithError("bench model failed to load");
  const auto rows = eemc_bench::benchRows(eemc_bench::kBatchRows);
  std::size_t i = 0;
  for (auto _ : state) {
    const float* row = rows.data() + (i++ % eemc_bench::kBatchRows) * eemc_bench::kFeatures;
    benchmark::DoNotOptimize(forest->predict({row, static_cast<std::size_t>(eemc_bench::kFeatures)}));
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_GbtPredictRow_eemc);

void BM_GbtPredictBatch_eemc(benchmark::State& state) {
  const auto* forest = benchForest();
  if (!forest) return state.SkipWithError("bench model failed to load");
  const auto rows = eemc_bench::benchRows(eemc_bench::kBatchRows);
  std::vector<float> out(eemc_bench::kBatchRows);
  for (auto _ : state) {
    if (!forest->predictBatch(rows, out).ok()) return state.SkipWithError("predictBatch failed");
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * eemc_bench::kBatchRows);
}
BENCHMARK(BM_GbtPredictBatch_eemc)->Unit(benchmark::kMicrosecond);

void BM_MlpPredict_eemc(benchmark::State& state) {
  // The generator decoder's shape (docs/method.md) 5 -> 10 -> 15 -> 20 -> 25 (ReLU / linear), from the parity fixtures.
  auto mlp = eemc::loadMlp(std::string(EEMC_SOURCE_DIR) + "/tests/data/models/mlp/mixed_numpy.json");
  if (!mlp) return state.SkipWithError(mlp.error().message.c_str());
  auto ws = mlp->makeWorkspace();
  std::vector<double> in = {0.1, -0.2, 0.3, 0.05, -0.4}, out(mlp->outputSize());
  for (auto _ : state) {
    in[0] += 1e-9;  // defeat hoisting
    if (!mlp->predict(in, out, ws).ok()) return state.SkipWithError("predict failed");
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_MlpPredict_eemc);

void BM_GbtLoad_eemc(benchmark::State& state) {
  const std::string& path = eemc_bench::synthModelPath();
  for (auto _ : state) {
    auto f = eemc::loadGradientBoostedForest(path);
    benchmark::DoNotOptimize(f.ok());
  }
}
BENCHMARK(BM_GbtLoad_eemc)->Unit(benchmark::kMillisecond);

// The shipped bundle, as a game loads it: the JSON manifest and its 33 forest dumps, or the binary pack
// (`eemc pack`), from the file each time (the page cache keeps the reads off the disk).
void BM_BundleLoadJson(benchmark::State& state) {
  const std::string path = std::string(EEMC_SOURCE_DIR) + "/models/eemc-models.json";
  for (auto _ : state) {
    auto b = eemc::loadModelBundle(path);
    if (!b) return state.SkipWithError(b.error().message.c_str());
    benchmark::DoNotOptimize(b->classifierContextWindows());
  }
}
BENCHMARK(BM_BundleLoadJson)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_BundleLoadPack(benchmark::State& state) {
  const std::string path = std::string(EEMC_SOURCE_DIR) + "/models/eemc-models.pack";
  for (auto _ : state) {
    auto b = eemc::loadModelPack(path);
    if (!b) return state.SkipWithError(b.error().message.c_str());
    benchmark::DoNotOptimize(b->classifierContextWindows());
  }
}
BENCHMARK(BM_BundleLoadPack)->Unit(benchmark::kMillisecond);

// One keyframe's classification (standardise, three forests, with the context mean), what a stream pays
// every 1/6 s, over the bundled walk's keyframes in turn. The shipped bundle; with
// EEMC_BENCH_COMPARE_MODELS=path/to/eemc-models.json also that bundle, in the same run, for a ratio.
void classifyKeyframes(benchmark::State& state, const std::string& path) {
  auto b = eemc::loadModelBundle(path);
  if (!b) return state.SkipWithError(b.error().message.c_str());
  auto keyframes = eemc::extractClipFeatures(eemc::makeSampleWalk());
  if (!keyframes || keyframes->empty()) return state.SkipWithError("the bundled walk gave no keyframes");
  eemc::FeatureContext context(b->classifierContextWindows());
  std::size_t k = 0;
  for (auto _ : state) {
    const eemc::LmaKeyframe& kf = (*keyframes)[k];
    context.add(kf.features);
    const eemc::Pad pad = b->classify(kf.features, context.mean());
    benchmark::DoNotOptimize(pad.p);  // all three axes: an unused axis' forest would be optimised away
    benchmark::DoNotOptimize(pad.a);
    benchmark::DoNotOptimize(pad.d);
    k = k + 1 == keyframes->size() ? 0 : k + 1;
  }
}

const int kClassifyRegistered = [] {
  benchmark::RegisterBenchmark("BM_ClassifyKeyframe",
                               [](benchmark::State& s) { classifyKeyframes(s, std::string(EEMC_SOURCE_DIR) + "/models/eemc-models.json"); });
  if (const char* other = std::getenv("EEMC_BENCH_COMPARE_MODELS"); other && *other)
    benchmark::RegisterBenchmark("BM_ClassifyKeyframe_compare", [path = std::string(other)](benchmark::State& s) { classifyKeyframes(s, path); });
  return 0;
}();

}  // namespace
