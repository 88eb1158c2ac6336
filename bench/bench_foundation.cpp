// Foundation benchmarks: BVH parsing and forward kinematics.
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>
#include <string>

#include <eemc/bvh/bvh.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "bench_data.hpp"

namespace {

// A real dataset clip when ../shared is present, else the bundled sample (the name says which).
std::string benchClipText(std::string& label) {
  std::ifstream in(eemc_bench::capturedWalkPath(), std::ios::binary);
  if (in) {
    std::ostringstream ss;
    ss << in.rdbuf();
    label = "bandai walk_normal_001";
    return ss.str();
  }
  label = "sample walk";
  return eemc::writeBvhString(eemc::makeSampleWalk());
}

void BM_BvhLoad(benchmark::State& state) {
  std::string label;
  const std::string text = benchClipText(label);
  int frames = 0;
  for (auto _ : state) {
    auto clip = eemc::readBvhString(text, "bench.bvh");
    if (!clip) {
      state.SkipWithError(clip.error().message.c_str());
      return;
    }
    frames = clip->frameCount;
    benchmark::DoNotOptimize(clip->values.data());
  }
  state.SetItemsProcessed(state.iterations() * frames);
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(text.size()));
  state.SetLabel(label);
}
BENCHMARK(BM_BvhLoad)->Unit(benchmark::kMicrosecond);

void BM_ForwardKinematics(benchmark::State& state) {
  const eemc::BvhClip clip = eemc::makeSampleWalk();
  const int n = clip.skeleton.jointCount();
  eemc::Pose pose(n);
  clip.poseInto(clip.frameCount / 2, pose);
  std::vector<eemc::Vec3> wp(n);
  std::vector<eemc::Quat> wr(n);
  for (auto _ : state) {
    eemc::forwardKinematics(clip.skeleton, pose, wp, wr);
    benchmark::DoNotOptimize(wp.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.SetLabel(std::to_string(n) + " joints");
}
BENCHMARK(BM_ForwardKinematics);

}  // namespace
