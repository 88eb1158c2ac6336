// Physics character (docs/physics.md): one 30 Hz control step = policy + EmotionController edit +
// 20 Bullet substeps of 1/600 s. The realtime_factor counter is simulated seconds per wall second.
// Uses the bundled procedural walk, so it needs no data.
#include <benchmark/benchmark.h>

#include <memory>

#include <eemc/io/model_bundle_json.hpp>
#include <eemc/offline/sample_motion.hpp>
#include <eemc/physics/physics_simulation.hpp>

namespace {

std::shared_ptr<const eemc::ModelBundle> physicsModels() {
  static auto m = [] {
    auto b = eemc::loadModelBundle(std::string(EEMC_SOURCE_DIR) + "/models/eemc-models.json");
    return b ? std::make_shared<const eemc::ModelBundle>(std::move(b).value()) : nullptr;
  }();
  return m;
}

const eemc::BvhClip& physicsClip() {
  static const eemc::BvhClip c = eemc::makeSampleWalk();
  return c;
}

std::unique_ptr<eemc::physics::PhysicsSimulation<eemc::Skeleton>> makeSim(bool edited, double seconds) {
  eemc::physics::PhysicsRunSettings rs;
  rs.seconds = seconds;
  auto sim = eemc::physics::PhysicsSimulation<eemc::Skeleton>::create(physicsClip(), physicsModels(), rs).value();
  if (edited)
    (void)sim->prepareEdit(eemc::Pad{-0.6f, -0.4f, -0.3f});
  else
    (void)sim->prepareBaseline();
  sim->reserve(seconds);
  (void)sim->step();  // the first step places the body
  return sim;
}

void BM_PhysicsStep(benchmark::State& state) {
  const bool edited = state.range(0) != 0;
  const double horizon = 60.0;
  auto sim = makeSim(edited, horizon);
  for (auto _ : state) {
    if (sim->time() > horizon - 0.1) {
      state.PauseTiming();
      sim = makeSim(edited, horizon);
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(sim->step());
  }
  state.counters["realtime_factor"] = benchmark::Counter(static_cast<double>(state.iterations()) / 30.0, benchmark::Counter::kIsRate);
  state.SetLabel(edited ? "Sad edit in the loop" : "unedited");
}
BENCHMARK(BM_PhysicsStep)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The Bullet part alone: one substep with fixed targets.
void BM_PhysicsSubstep(benchmark::State& state) {
  auto sim = makeSim(false, 2.0);
  for (auto _ : state) benchmark::DoNotOptimize(sim->humanoid().substep());
  state.counters["realtime_factor"] = benchmark::Counter(static_cast<double>(state.iterations()) / 600.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PhysicsSubstep)->Unit(benchmark::kMicrosecond);

}  // namespace
