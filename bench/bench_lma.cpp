// LMA feature extraction: one streamed push, and whole clips (role positions, or poses through FK).
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include <eemc/bvh/bvh.hpp>
#include <eemc/offline/lma_clip_features.hpp>
#include <eemc/offline/role_track.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "bench_data.hpp"

namespace {

// A real dataset clip when ../shared is present, else the bundled sample (the label says which).
eemc::BvhClip lmaBenchClip(std::string& label) {
  if (auto clip = eemc::readBvhFile(eemc_bench::capturedWalkPath())) {
    label = "bandai walk_normal_001 (195 frames)";
    return std::move(clip).value();
  }
  label = "sample walk";
  return eemc::makeSampleWalk();
}

// Cost of one push of 15 role positions (windows close every 5th push at 30 Hz, included).
void BM_LmaPush(benchmark::State& state) {
  std::string label;
  const auto track = eemc::roleTrackOf(lmaBenchClip(label));
  if (!track) {
    state.SkipWithError(track.error().message.c_str());
    return;
  }
  auto ex = eemc::LmaFeatureExtractor::create(track->bodyScale, track->restSpine);
  std::size_t f = 0;
  for (auto _ : state) {
    auto r = ex->push(track->frames[f], track->frameTime);
    benchmark::DoNotOptimize(r);
    if (++f == track->frames.size()) f = 0;  // a jump back to frame 0 is just another sample
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(label);
}
BENCHMARK(BM_LmaPush);

// Whole clip from role positions: frames per second (items) of extractClipFeatures.
void BM_LmaClip(benchmark::State& state) {
  std::string label;
  const auto track = eemc::roleTrackOf(lmaBenchClip(label));
  if (!track) {
    state.SkipWithError(track.error().message.c_str());
    return;
  }
  for (auto _ : state) {
    auto keys = eemc::extractClipFeatures(*track);
    benchmark::DoNotOptimize(keys);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(track->frames.size()));
  state.SetLabel(label);
}
BENCHMARK(BM_LmaClip);

// Whole clip streamed from local poses: forward kinematics + push per frame (pushPose).
void BM_LmaClipFromPoses(benchmark::State& state) {
  std::string label;
  const eemc::BvhClip clip = lmaBenchClip(label);
  const eemc::Skeleton& s = clip.skeleton;
  const std::vector<eemc::Pose> poses = clip.poses();
  std::vector<eemc::Vec3> wp(s.jointCount());
  std::vector<eemc::Quat> wr(s.jointCount());
  auto ex = eemc::lmaFeatureExtractorFor(s);
  for (auto _ : state) {
    ex->reset();
    for (const auto& p : poses) {
      auto r = eemc::pushPose(*ex, s, std::span<const eemc::Vec3>(p.translations), std::span<const eemc::Quat>(p.rotations), clip.frameTime,
                              std::span<eemc::Vec3>(wp), std::span<eemc::Quat>(wr));
      benchmark::DoNotOptimize(r);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(poses.size()));
  state.SetLabel(label);
}
BENCHMARK(BM_LmaClipFromPoses);

}  // namespace
