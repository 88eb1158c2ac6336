// XGBoost's own CPU predictor through its C API (libxgboost-dev) on the same synthetic model as
// bench_models.cpp: per-row inplace prediction (XGBoosterPredictFromDense, the fastest per-row path)
// and a 1000-row batch. nthread = 1, so both libraries use one core. Built only when CMake finds
// xgboost/c_api.h and libxgboost (bench/CMakeLists.txt).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <xgboost/c_api.h>

#include <eemc/io/gradient_boosted_forest_json.hpp>
#include <eemc/models/gradient_boosted_forest.hpp>

#include "../models_bench_model.hpp"

namespace {

std::string arrayInterface(const float* data, int rows, int cols) {
  return "{\"data\": [" + std::to_string(reinterpret_cast<std::uintptr_t>(data)) + ", true], \"shape\": [" + std::to_string(rows) + ", " +
         std::to_string(cols) + "], \"typestr\": \"<f4\", \"version\": 3}";
}

const char* kPredictConfig =
    "{\"type\": 0, \"training\": false, \"iteration_begin\": 0, \"iteration_end\": 0, \"strict_shape\": false, "
    "\"missing\": NaN, \"cache_id\": 0}";

struct Xgb {
  BoosterHandle booster = nullptr;
  std::string error;
  float maxParityError = 0;  // vs eemc on the bench rows; checked before any timing
};

const Xgb& xgb() {
  static const Xgb x = [] {
    Xgb r;
    if (XGBoosterCreate(nullptr, 0, &r.booster) != 0 || XGBoosterLoadModel(r.booster, eemc_bench::synthModelPath().c_str()) != 0 ||
        XGBoosterSetParam(r.booster, "nthread", "1") != 0) {
      r.error = XGBGetLastError();
      return r;
    }
    auto forest = eemc::loadGradientBoostedForest(eemc_bench::synthModelPath());
    if (!forest) {
      r.error = forest.error().message;
      return r;
    }
    const auto rows = eemc_bench::benchRows(eemc_bench::kBatchRows);
    const auto ai = arrayInterface(rows.data(), eemc_bench::kBatchRows, eemc_bench::kFeatures);
    const bst_ulong* shape = nullptr;
    bst_ulong dim = 0;
    const float* result = nullptr;
    if (XGBoosterPredictFromDense(r.booster, ai.c_str(), kPredictConfig, nullptr, &shape, &dim, &result) != 0) {
      r.error = XGBGetLastError();
      return r;
    }
    for (int i = 0; i < eemc_bench::kBatchRows; ++i) {
      const float e = forest->predict({rows.data() + i * eemc_bench::kFeatures, static_cast<std::size_t>(eemc_bench::kFeatures)});
      r.maxParityError = std::fmax(r.maxParityError, std::fabs(e - result[i]) / std::fmax(1.0f, std::fabs(result[i])));
    }
    if (r.maxParityError > 1e-6f) r.error = "eemc and XGBoost disagree on the bench model";
    return r;
  }();
  return x;
}

void BM_GbtPredictRow_xgboost(benchmark::State& state) {
  const Xgb& x = xgb();
  if (!x.error.empty()) return state.SkipWithError(x.error.c_str());
  const auto rows = eemc_bench::benchRows(eemc_bench::kBatchRows);
  // The array-interface strings are built up front: only XGBoost's work is timed.
  std::vector<std::string> ai;
  for (int i = 0; i < eemc_bench::kBatchRows; ++i) ai.push_back(arrayInterface(rows.data() + i * eemc_bench::kFeatures, 1, eemc_bench::kFeatures));
  std::size_t i = 0;
  const bst_ulong* shape = nullptr;
  bst_ulong dim = 0;
  const float* result = nullptr;
  for (auto _ : state) {
    if (XGBoosterPredictFromDense(x.booster, ai[i++ % eemc_bench::kBatchRows].c_str(), kPredictConfig, nullptr, &shape, &dim, &result) != 0) {
      return state.SkipWithError(XGBGetLastError());
    }
    benchmark::DoNotOptimize(result[0]);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
  state.counters["parity_max_rel_err"] = x.maxParityError;
}
BENCHMARK(BM_GbtPredictRow_xgboost);

void BM_GbtPredictBatch_xgboost(benchmark::State& state) {
  const Xgb& x = xgb();
  if (!x.error.empty()) return state.SkipWithError(x.error.c_str());
  const auto rows = eemc_bench::benchRows(eemc_bench::kBatchRows);
  const auto ai = arrayInterface(rows.data(), eemc_bench::kBatchRows, eemc_bench::kFeatures);
  const bst_ulong* shape = nullptr;
  bst_ulong dim = 0;
  const float* result = nullptr;
  for (auto _ : state) {
    if (XGBoosterPredictFromDense(x.booster, ai.c_str(), kPredictConfig, nullptr, &shape, &dim, &result) != 0) {
      return state.SkipWithError(XGBGetLastError());
    }
    benchmark::DoNotOptimize(result[0]);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * eemc_bench::kBatchRows);
}
BENCHMARK(BM_GbtPredictBatch_xgboost)->Unit(benchmark::kMicrosecond);

}  // namespace
