// One side of bench/ab: compiled twice by run.sh, against two copies of include/ (the baseline and the
// change), with -Deemc=eemcA / -Deemc=eemcB so both live in one binary, and -DAB_SIDE=abA / abB for the
// entry points. Workload 0 is the bundled synthetic walk edited toward (-0.6, -0.4, -0.3) (the
// BM_ControllerFrame case), 1-6 the captured walk edited toward the six test emotions.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <x86intrin.h>

#include <eemc/bvh/bvh.hpp>
#include <eemc/emotion_controller.hpp>
#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/offline/sample_motion.hpp>

#define AB_CAT2(a, b) a##b
#define AB_CAT(a, b) AB_CAT2(a, b)
// Each side is its own shared object built with hidden visibility (run.sh), so only these entry
// points are seen from outside and each side keeps its own copies of Eigen's and glm's inline code,
// even when the two sides use different compilers or -march flags.
#define AB_FN(name) __attribute__((visibility("default"))) AB_CAT(AB_SIDE, name)

namespace {

using namespace eemc;

struct Workload {
  const BvhClip* clip = nullptr;
  Pad target;
  std::vector<Pose> poses;
};

struct Side {
  std::shared_ptr<const ModelBundle> models;
  BvhClip synthetic, captured;
  std::vector<Workload> workloads;
  std::vector<EmotionController<Skeleton>> timed;  // one per workload, fully blended
  std::vector<std::size_t> next;
};

Side& side() {
  static Side s;
  return s;
}

// Has seen the clip once (the synthetic walk: 90 frames), then shows the edit fully blended.
EmotionController<Skeleton> prepared(const Workload& w, const std::shared_ptr<const ModelBundle>& models) {
  auto ctl = EmotionController<Skeleton>::create(w.clip->skeleton, models).value();
  Pose in(w.clip->skeleton.jointCount()), out(w.clip->skeleton.jointCount());
  const int warm = std::max(90, w.clip->frameCount);
  for (int f = 0; f < warm; ++f) {
    w.clip->poseInto(f % w.clip->frameCount, in);
    (void)ctl.update(in, w.clip->frameTime, out);
  }
  (void)ctl.setTargetPAD(w.target);
  (void)ctl.finishSynthesis();
  ctl.completeTransition();
  return ctl;
}

}  // namespace

// Returns an error message, or empty on success.
std::string AB_FN(Setup)(const std::string& modelsPath, const std::string& capturedPath) {
  Side& s = side();
  auto bundle = eemc::loadModelBundle(modelsPath);
  if (!bundle) return bundle.error().message;
  s.models = std::make_shared<const ModelBundle>(std::move(bundle).value());
  auto clip = readBvhFile(capturedPath);
  if (!clip) return clip.error().message;
  s.captured = std::move(clip).value();
  s.synthetic = makeSampleWalk();
  s.workloads.push_back({&s.synthetic, Pad{-0.6f, -0.4f, -0.3f}, {}});
  for (const auto name : kTestEmotions) s.workloads.push_back({&s.captured, findEmotionPreset(name).value().pad, {}});
  for (Workload& w : s.workloads) {
    for (int f = 0; f < w.clip->frameCount; ++f) w.poses.push_back(w.clip->pose(f));
    s.timed.push_back(prepared(w, s.models));
    s.next.push_back(0);
  }
  return {};
}

int AB_FN(WorkloadCount)() { return static_cast<int>(side().workloads.size()); }

// `frames` frames of workload w on its timed controller; time-stamp counter cycles.
std::uint64_t AB_FN(Run)(int w, int frames) {
  Side& s = side();
  EmotionController<Skeleton>& ctl = s.timed[w];
  const Workload& wl = s.workloads[w];
  Pose out(wl.clip->skeleton.jointCount());
  const std::uint64_t t0 = __rdtsc();
  for (int f = 0; f < frames; ++f) (void)ctl.update(wl.poses[s.next[w]++ % wl.poses.size()], wl.clip->frameTime, out);
  return __rdtsc() - t0;
}

// A fresh controller's edited frames of workload w (one pass over the clip after the warm-up), as
// world joint positions in metres, and its mean IK iterations.
std::vector<double> AB_FN(Positions)(int w, double& meanIterations) {
  Side& s = side();
  const Workload& wl = s.workloads[w];
  auto ctl = prepared(wl, s.models);
  const Skeleton& sk = wl.clip->skeleton;
  const double metres = canonicalFrameOf(sk).metresPerUnit;
  Pose out(sk.jointCount());
  std::vector<Vec3> wp(sk.jointCount());
  std::vector<Quat> wr(sk.jointCount());
  std::vector<double> positions;
  double iterations = 0.0;
  for (const Pose& in : wl.poses) {
    (void)ctl.update(in, wl.clip->frameTime, out);
    iterations += ctl.lastFrame().ik.spineIterations;
    forwardKinematics(sk, out, wp, wr);
    for (const Vec3& p : wp) positions.insert(positions.end(), {p.x * metres, p.y * metres, p.z * metres});
  }
  meanIterations = iterations / static_cast<double>(wl.poses.size());
  return positions;
}
