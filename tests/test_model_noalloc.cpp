// The real-time paths (forest predict, MLP predict with a workspace, bundle classify/generate) must not
// touch the heap. This file replaces the global operator new/delete for the test binary with counting
// versions (per thread, so other threads' work cannot blur the count); they allocate with malloc as usual.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <new>
#include <vector>

#include <eemc/gradient_boosted_forest.hpp>
#include <eemc/mlp.hpp>
#include <eemc/model_bundle.hpp>

#include "models_test_util.hpp"

// Under AddressSanitizer the runtime owns operator new (and checks new/free pairing), so the counting
// replacement is left out there and the test is skipped; the Release and TSan builds run it.
#if defined(__SANITIZE_ADDRESS__)
#define EEMC_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define EEMC_COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef EEMC_COUNT_ALLOCATIONS
#define EEMC_COUNT_ALLOCATIONS 1
#endif

namespace {
thread_local std::size_t tAllocations = 0;
}

#if EEMC_COUNT_ALLOCATIONS
// GCC flags free() on memory from operator new; here both sides of the pair are ours and use malloc/free.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) {
  ++tAllocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif

using namespace eemc;
using eemc_test::modelData;

TEST_CASE("no allocation: the counter sees allocations (control)", "[noalloc]") {
  if (!EEMC_COUNT_ALLOCATIONS) {
    WARN("allocation counting is off under AddressSanitizer");
    return;
  }
  const std::size_t before = tAllocations;
  auto* v = new std::vector<int>(100);
  delete v;
  CHECK(tAllocations - before >= 2);
}

TEST_CASE("no allocation in predict paths", "[noalloc][gbt][mlp][bundle]") {
  if (!EEMC_COUNT_ALLOCATIONS) {
    WARN("allocation counting is off under AddressSanitizer");
    return;
  }
  auto forest = GradientBoostedForest::loadFile(modelData("gbt/d12_t8_missing.json"));
  auto mlp = Mlp::loadFile(modelData("mlp/tanh_scaled.json"));
  auto bundle = ModelBundle::load(modelData("bundle/eemc-models.json"));
  REQUIRE(forest.ok());
  REQUIRE(mlp.ok());
  REQUIRE(bundle.ok());
  std::vector<float> row(8, 0.25f), rows(8 * 100, -0.5f), out(100);
  std::vector<double> in(4, 1.0), y(3);
  auto ws = mlp->makeWorkspace();
  auto gws = bundle->makeGeneratorWorkspace();
  LmaFeatureVector feats{}, gen{};
  float sink = 0;

  const std::size_t before = tAllocations;
  for (int k = 0; k < 10; ++k) {
    sink += forest->predict(row);
    REQUIRE(forest->predictBatch(rows, out).ok());
    REQUIRE(mlp->predict(in, y, ws).ok());
    const Pad p = bundle->classify(feats);
    REQUIRE(bundle->generate(p, gen, gws).ok());
    REQUIRE(bundle->generateDirect(p, gen).ok());
  }
  const std::size_t allocations = tAllocations - before;
  CHECK(allocations == 0);
  CHECK(std::isfinite(sink));
}
