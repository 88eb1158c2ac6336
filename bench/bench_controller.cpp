// Synthesis benchmarks: IK, one controller frame, synthesis, and a crowd.
#include <benchmark/benchmark.h>
#include <cmath>

#include <algorithm>
#include <array>
#include <atomic>
#include <barrier>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <eemc/bvh/bvh.hpp>
#include <eemc/crowd_update.hpp>
#include <eemc/emotion_controller.hpp>
#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/offline/sample_motion.hpp>
#include <eemc/synthesis/synthesis_budget.hpp>

#include "bench_data.hpp"

namespace {

std::shared_ptr<const eemc::ModelBundle> models() {
  static auto m = [] {
    auto b = eemc::loadModelBundle(std::string(EEMC_SOURCE_DIR) + "/models/eemc-models.json");
    return b ? std::make_shared<const eemc::ModelBundle>(std::move(b).value()) : nullptr;
  }();
  return m;
}

const eemc::BvhClip& clip() {
  static const eemc::BvhClip c = eemc::makeSampleWalk();
  return c;
}

// The benchmarks decode every frame of a clip before timing (BvhClip::poses()): the timed loops then
// only index (pausing the timer per iteration would add about a microsecond of Google Benchmark's own
// bookkeeping).

// A controller that has seen `warmup` frames and shows a fully blended Sad edit (unless !withEdit); a sibling of
// `prototype` when given (sharing its IK tables, as a crowd of one rig should).
eemc::EmotionController<eemc::Skeleton> editedController(int warmup = 90, const eemc::EmotionController<eemc::Skeleton>* prototype = nullptr,
                                                         bool withEdit = true) {
  auto ctl = prototype ? prototype->sibling() : eemc::EmotionController<eemc::Skeleton>::create(clip().skeleton, models()).value();
  eemc::Pose in(clip().skeleton.jointCount()), out(clip().skeleton.jointCount());
  for (int f = 0; f < warmup; ++f) {
    if (f == 40 && withEdit) (void)ctl.setTargetPAD(-0.6f, -0.4f, -0.3f);
    clip().poseInto(f % clip().frameCount, in);
    (void)ctl.update(in, clip().frameTime, out);
  }
  return ctl;
}

// One IK solve of the synthetic walk's Sad edit, frames 29 and 30 in turn, each warm from the other's
// solve: the frame-to-frame change the controller's solves see.
void BM_IkSolve(benchmark::State& state) {
  const eemc::Skeleton& s = clip().skeleton;
  auto solver = eemc::BodyIkSolver<eemc::Skeleton>::create(s).value();
  eemc::BodyIkContext ctx;
  ctx.prepare(solver);
  std::vector<eemc::Vec3> wp(s.jointCount());
  std::vector<eemc::Quat> wr(s.jointCount());
  auto targetsOf = [&](const eemc::Pose& pose, eemc::HeadingFrame& h) {
    eemc::forwardKinematics(s, pose, wp, wr);
    eemc::PerRole<eemc::Vec3> roles{}, local{};
    eemc::canonicalRolePositions(s, wp, roles);
    h = eemc::headingFrameOf(roles);
    for (std::size_t r = 0; r < eemc::kRoleCount; ++r) local[r] = h.toLocal(roles[r]);
    const eemc::RuleTargets t = eemc::applyHeuristicRules(local, {0.8, 1.2, 0.8, 0.8, 1.2, 1.2, 0.7}, {-0.6f, -0.4f, -0.3f}, solver.bodyFactor());
    eemc::BodyIkTargets targets;
    targets.pelvis = h.toWorld(t.pelvis);
    targets.neck = h.toWorld(t.neck);
    for (int side = 0; side < 2; ++side) {
      targets.wrist[side] = h.toWorld(t.wrist[side]);
      targets.elbow[side] = h.toWorld(t.elbow[side]);
      targets.ankle[side] = h.toWorld(t.ankle[side]);
    }
    targets.neckPitch = t.neckPitch;
    targets.neckPitchWeight = 1.0;
    return targets;
  };
  eemc::HeadingFrame h29, h30;
  const eemc::Pose base29 = clip().pose(29), base30 = clip().pose(30);
  const eemc::BodyIkTargets t29 = targetsOf(base29, h29), t30 = targetsOf(base30, h30);
  eemc::Pose p = base29;
  solver.solve(p.translations, p.rotations, t29, h29, 0.0, ctx);
  int iterations = 0;
  bool odd = false;
  for (auto _ : state) {
    const eemc::Pose& base = odd ? base29 : base30;
    std::copy(base.translations.begin(), base.translations.end(), p.translations.begin());
    std::copy(base.rotations.begin(), base.rotations.end(), p.rotations.begin());
    iterations = solver.solve(p.translations, p.rotations, odd ? t29 : t30, odd ? h29 : h30, clip().frameTime, ctx).spineIterations;
    odd = !odd;
    benchmark::DoNotOptimize(p.rotations.data());
  }
  state.SetLabel("spine " + std::to_string(solver.spine().chain().size()) + " joints, " + std::to_string(iterations) + " iterations");
}
BENCHMARK(BM_IkSolve)->Unit(benchmark::kMicrosecond);

void BM_ControllerFrame(benchmark::State& state) {
  if (!models()) {
    state.SkipWithError("models/eemc-models.json not loadable");
    return;
  }
  auto ctl = editedController();
  const std::vector<eemc::Pose> poses = clip().poses();
  eemc::Pose out(clip().skeleton.jointCount());
  std::size_t f = 90;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ctl.update(poses[f++ % poses.size()], clip().frameTime, out).ok());
  }
  state.SetLabel("expression layer + rules + IK + 2x extraction + classification of the shown motion");
}
BENCHMARK(BM_ControllerFrame)->Unit(benchmark::kMicrosecond);

// The bundled skeleton as an engine sees it: its poses one float transform per joint, the quaternion
// (x, y, z, w), a scale beside it (an FTransform-like struct), declared through the traits.
struct FloatTransform {
  float rotation[4];
  float translation[3];
  float scale[3];
};
struct FloatRig {
  const eemc::Skeleton* skeleton;
};

}  // namespace

template <>
struct eemc::SkeletonTraits<FloatRig> {
  static int jointCount(const FloatRig& r) { return r.skeleton->jointCount(); }
  static int parent(const FloatRig& r, int j) { return r.skeleton->parent(j); }
  static Vec3 restOffset(const FloatRig& r, int j) { return r.skeleton->restOffset(j); }
  static int roleJoint(const FloatRig& r, Role role) { return r.skeleton->roleJoint(role); }
  static Axis upAxis(const FloatRig& r) { return r.skeleton->upAxis(); }
  static double metresPerUnit(const FloatRig& r) { return r.skeleton->metresPerUnit(); }
  using LocalTransform = FloatTransform;
  static Vec3 localTranslation(const FloatTransform& t) { return {t.translation[0], t.translation[1], t.translation[2]}; }
  static Quat localRotation(const FloatTransform& t) { return Quat(t.rotation[3], t.rotation[0], t.rotation[1], t.rotation[2]); }
  static void setLocal(FloatTransform& t, const Vec3& p, const Quat& q) {
    t.translation[0] = static_cast<float>(p.x), t.translation[1] = static_cast<float>(p.y), t.translation[2] = static_cast<float>(p.z);
    t.rotation[0] = static_cast<float>(q.x), t.rotation[1] = static_cast<float>(q.y), t.rotation[2] = static_cast<float>(q.z);
    t.rotation[3] = static_cast<float>(q.w);
  }
};

namespace {

// BM_ControllerFrame on the float rig: the engine's transforms read and written in the controller's
// own conversion pass (Copied: the game converting them to double Poses and back itself, as it had to).
void runControllerFrameFloat(benchmark::State& state, bool gameCopies) {
  if (!models()) {
    state.SkipWithError("models/eemc-models.json not loadable");
    return;
  }
  using T = eemc::SkeletonTraits<FloatRig>;
  const FloatRig rig{&clip().skeleton};
  auto ctl = eemc::EmotionController<FloatRig>::create(rig, models()).value();
  const auto n = static_cast<std::size_t>(clip().skeleton.jointCount());
  std::vector<std::vector<FloatTransform>> poses;
  for (const eemc::Pose& p : clip().poses()) {
    std::vector<FloatTransform> f(n, FloatTransform{{0, 0, 0, 1}, {0, 0, 0}, {1, 1, 1}});
    for (std::size_t j = 0; j < n; ++j) T::setLocal(f[j], p.translations[j], p.rotations[j]);
    poses.push_back(std::move(f));
  }
  std::vector<FloatTransform> out(n, FloatTransform{{0, 0, 0, 1}, {0, 0, 0}, {1, 1, 1}});
  for (int f = 0; f < 90; ++f) {
    if (f == 40) (void)ctl.setTargetPAD(-0.6f, -0.4f, -0.3f);
    (void)ctl.update(poses[static_cast<std::size_t>(f) % poses.size()], clip().frameTime, out);
  }
  eemc::Pose in(static_cast<int>(n)), edited(static_cast<int>(n));
  std::size_t f = 90;
  for (auto _ : state) {
    const std::vector<FloatTransform>& pose = poses[f++ % poses.size()];
    if (gameCopies) {
      for (std::size_t j = 0; j < n; ++j) in.translations[j] = T::localTranslation(pose[j]), in.rotations[j] = T::localRotation(pose[j]);
      benchmark::DoNotOptimize(ctl.update(in, clip().frameTime, edited).ok());
      for (std::size_t j = 0; j < n; ++j) T::setLocal(out[j], edited.translations[j], edited.rotations[j]);
    } else {
      benchmark::DoNotOptimize(ctl.update(pose, clip().frameTime, out).ok());
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.SetLabel(gameCopies ? "float transforms, the game's own copies to and from double" : "float transforms through the traits");
}
void BM_ControllerFrameFloat(benchmark::State& state) { runControllerFrameFloat(state, false); }
void BM_ControllerFrameFloatCopied(benchmark::State& state) { runControllerFrameFloat(state, true); }
BENCHMARK(BM_ControllerFrameFloat)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ControllerFrameFloatCopied)->Unit(benchmark::kMicrosecond);

void BM_SetTargetPAD(benchmark::State& state) {
  if (!models()) {
    state.SkipWithError("models/eemc-models.json not loadable");
    return;
  }
  auto ctl = editedController(400);  // 60 baseline keyframes for the fit
  bool flip = false;
  for (auto _ : state) {
    (void)ctl.setTargetPAD(flip ? eemc::Pad{0.8f, 0.5f, 0.15f} : eemc::Pad{-0.5f, 0.8f, 0.9f});
    flip = !flip;
    benchmark::DoNotOptimize(ctl.finishSynthesis().ok());
  }
  state.SetLabel("generator + " + std::to_string(ctl.synthesisStageCount() - 2) + " coefficient fits + the effort fit over " +
                 std::to_string(ctl.baselineKeyframes()) + " keyframes");
}
BENCHMARK(BM_SetTargetPAD)->Unit(benchmark::kMicrosecond);

// What each synthesis stage adds to a frame, for sizing a SynthesisBudget: a controller with a full
// baseline of Arg keyframes is given a new target, and each frame that runs a stage is timed against the
// median of the steady frames after its edit has blended in (Arg 1: the direct generator, 0, or the
// autoencoder's, 1). Counters: the median extra microseconds of
// the generator, of a rule coefficient's fit (the four fitted beside the layer, pooled) and of the effort
// fit, beside the controller's own estimates (EditSynthesis::nextStageCost()).
void BM_SynthesisStages(benchmark::State& state) {
  if (!models()) {
    state.SkipWithError("models/eemc-models.json not loadable");
    return;
  }
  using Clock = std::chrono::steady_clock;
  eemc::ControllerSettings settings;
  settings.synthesis.baselineCapacity = static_cast<int>(state.range(0));
  if (state.range(1) == 1) settings.synthesis.generator = eemc::GeneratorMode::kAutoencoder;
  auto ctl = eemc::EmotionController<eemc::Skeleton>::create(clip().skeleton, models(), settings).value();
  const std::vector<eemc::Pose> poses = clip().poses();
  eemc::Pose out(clip().skeleton.jointCount());
  std::size_t f = 0;
  auto frame = [&] {
    const auto t0 = Clock::now();
    benchmark::DoNotOptimize(ctl.update(poses[f++ % poses.size()], clip().frameTime, out).ok());
    return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  };
  for (int k = 0; k < 600; ++k) frame();
  const eemc::Pad targets[2] = {eemc::findEmotionPreset("Happy")->pad, eemc::findEmotionPreset("Sad")->pad};
  std::vector<double> generator, fits, effort, estimates[3];
  auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  int switches = 0;
  for (auto _ : state) {
    (void)ctl.setTargetPAD(targets[switches++ % 2]);
    std::vector<double> stageFrames, stageEstimates;
    while (ctl.synthesisStatus() == eemc::SynthesisStatus::kInProgress) {
      stageEstimates.push_back(ctl.nextSynthesisStageCost());
      stageFrames.push_back(frame());
    }
    for (int k = 0; k < 40; ++k) frame();  // the edit blends in
    std::vector<double> steadyFrames;
    for (int k = 0; k < 9; ++k) steadyFrames.push_back(frame());
    const double steady = median(steadyFrames);
    const std::size_t n = stageFrames.size();
    for (std::size_t s = 0; s < n; ++s) {
      const int kind = s == 0 ? 0 : s + 1 == n ? 2 : 1;
      (kind == 0 ? generator : kind == 2 ? effort : fits).push_back(stageFrames[s] - steady);
      estimates[kind].push_back(stageEstimates[s]);
    }
  }
  state.counters["generator_us"] = median(generator);
  state.counters["fit_us"] = median(fits);
  state.counters["effort_us"] = median(effort);
  state.counters["generator_est"] = median(estimates[0]);
  state.counters["fit_est"] = median(estimates[1]);
  state.counters["effort_est"] = median(estimates[2]);
  state.SetLabel(std::to_string(ctl.baselineKeyframes()) + " baseline keyframes, " + std::to_string(ctl.synthesisStageCount()) + " stages, " +
                 (state.range(1) == 1 ? "autoencoder" : "direct") + " generator");
}
BENCHMARK(BM_SynthesisStages)->Args({15, 0})->Args({30, 0})->Args({60, 0})->Args({60, 1})->Unit(benchmark::kMillisecond)->Iterations(200);

// 1,000 characters of one rig, each a sibling of one prototype (sharing its IK tables), each shown the
// Sad edit, spread over 30 keyframe phases; every character at full quality. BM_CrowdSeparate builds
// each with its own create().
void runCrowd(benchmark::State& state, bool siblings) {
  if (!models()) {
    state.SkipWithError("models/eemc-models.json not loadable");
    return;
  }
  const int n = static_cast<int>(state.range(0));
  std::optional<eemc::EmotionController<eemc::Skeleton>> prototype;
  if (siblings) prototype = eemc::EmotionController<eemc::Skeleton>::create(clip().skeleton, models()).value();
  std::vector<eemc::EmotionController<eemc::Skeleton>> crowd;
  crowd.reserve(n);
  for (int i = 0; i < n; ++i) crowd.push_back(editedController(60 + i % 30, prototype ? &*prototype : nullptr));
  const std::vector<eemc::Pose> poses = clip().poses();
  eemc::Pose out(clip().skeleton.jointCount());
  std::size_t f = 100;
  double iterations = 0.0;
  for (auto _ : state) {
    const eemc::Pose& in = poses[f++ % poses.size()];
    for (auto& c : crowd) {
      benchmark::DoNotOptimize(c.update(in, clip().frameTime, out).ok());
      iterations += c.lastFrame().ik.spineIterations;
    }
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.SetLabel("mean spine iterations " + std::to_string(iterations / static_cast<double>(state.iterations() * n)).substr(0, 4));
}
void BM_Crowd(benchmark::State& state) { runCrowd(state, true); }
void BM_CrowdSeparate(benchmark::State& state) { runCrowd(state, false); }
BENCHMARK(BM_Crowd)->Arg(1000)->Arg(100)->Arg(10)->Unit(benchmark::kMillisecond)->Iterations(20);
BENCHMARK(BM_CrowdSeparate)->Arg(1000)->Unit(benchmark::kMillisecond)->Iterations(20);

// n copies of 30 siblings showing the Sad edit at 30 keyframe phases, character i at levelOf(i) (far
// refreshes spread over the kFarRefreshFrames slots), warmed past the level switch and timed; one thread.
// Returns how many characters each level had.
template <class LevelOf>
std::array<int, 3> runCrowdAtLevels(benchmark::State& state, int n, LevelOf levelOf) {
  std::array<int, 3> counts{};
  if (!models()) {
    state.SkipWithError("models/eemc-models.json not loadable");
    return counts;
  }
  using Controller = eemc::EmotionController<eemc::Skeleton>;
  const auto prototype = Controller::create(clip().skeleton, models()).value();
  std::vector<Controller> phases;
  for (int i = 0; i < 30; ++i) phases.push_back(editedController(60 + i, &prototype));
  std::vector<Controller> crowd;
  crowd.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    crowd.push_back(phases[static_cast<std::size_t>(i % 30)]);
    const eemc::DetailLevel level = levelOf(i);
    (void)crowd.back().setDetailLevel(level, i % Controller::kFarRefreshFrames);
    ++counts[static_cast<std::size_t>(level)];
  }
  const std::vector<eemc::Pose> poses = clip().poses();
  eemc::Pose out(clip().skeleton.jointCount());
  std::size_t f = 100;
  // Past the switch: the rules' fade (far characters solve every frame through it), then two refresh
  // intervals.
  const int warmup = static_cast<int>(std::ceil(Controller::kDetailFadeSeconds / clip().frameTime)) + 2 * Controller::kFarRefreshFrames;
  for (int k = 0; k < warmup; ++k) {
    const eemc::Pose& in = poses[f++ % poses.size()];
    for (auto& c : crowd) (void)c.update(in, clip().frameTime, out);
  }
  for (auto _ : state) {
    const eemc::Pose& in = poses[f++ % poses.size()];
    for (auto& c : crowd) benchmark::DoNotOptimize(c.update(in, clip().frameTime, out).ok());
  }
  state.SetItemsProcessed(state.iterations() * n);
  return counts;
}

// A crowd at three levels of detail (DetailLevel): the first 1% of the characters at full quality,
// the next 9% middle, the rest far.
void BM_CrowdLod(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::array<int, 3> counts = runCrowdAtLevels(state, n, [n](int i) {
    return i < n / 100 ? eemc::DetailLevel::kFull : i < n / 10 ? eemc::DetailLevel::kMiddle : eemc::DetailLevel::kFar;
  });
  state.SetLabel(std::to_string(counts[0]) + " full, " + std::to_string(counts[1]) + " middle, " + std::to_string(counts[2]) + " far");
}
BENCHMARK(BM_CrowdLod)->Arg(10000)->Arg(1000)->Unit(benchmark::kMillisecond)->Iterations(40);

// What one level of detail costs per character: BM_CrowdLod's crowd of 1,000, every character at the
// level Arg names (0 full, 1 middle, 2 far).
void BM_CrowdLevel(benchmark::State& state) {
  const auto level = static_cast<eemc::DetailLevel>(state.range(0));
  runCrowdAtLevels(state, 1000, [level](int) { return level; });
  state.SetLabel(eemc::toString(level));
}
BENCHMARK(BM_CrowdLevel)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// BM_Crowd's crowd on worker threads, as a job system would run it: the crowd split into one batch per
// thread (updateCrowd, crowd_update.hpp), the calling thread taking the first batch and persistent
// workers the others, a barrier before and after each frame. Arg 1: threads. Wall-clock time.
void BM_CrowdThreads(benchmark::State& state) {
  if (!models()) {
    state.SkipWithError("models/eemc-models.json not loadable");
    return;
  }
  using Member = eemc::CrowdMember<eemc::Skeleton>;
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const auto prototype = eemc::EmotionController<eemc::Skeleton>::create(clip().skeleton, models()).value();
  std::vector<eemc::EmotionController<eemc::Skeleton>> crowd;
  crowd.reserve(n);
  for (int i = 0; i < n; ++i) crowd.push_back(editedController(60 + i % 30, &prototype));
  const std::vector<eemc::Pose> poses = clip().poses();
  eemc::Pose in(clip().skeleton.jointCount());
  // As BM_Crowd: every character reads one input pose; each thread's characters write one output.
  std::vector<eemc::Pose> outs(static_cast<std::size_t>(threads), eemc::Pose(clip().skeleton.jointCount()));
  std::vector<Member> members(static_cast<std::size_t>(n));
  std::vector<std::span<Member>> batches;
  for (int t = 0, first = 0; t < threads; ++t) {
    const int last = n * (t + 1) / threads;
    eemc::Pose& out = outs[static_cast<std::size_t>(t)];
    for (int i = first; i < last; ++i)
      members[static_cast<std::size_t>(i)] = {
          &crowd[static_cast<std::size_t>(i)], in.translations, in.rotations, out.translations, out.rotations, {}};
    batches.push_back(std::span<Member>(members).subspan(static_cast<std::size_t>(first), static_cast<std::size_t>(last - first)));
    first = last;
  }
  struct alignas(64) Tally {
    double iterations = 0.0;
  };
  std::vector<Tally> tallies(static_cast<std::size_t>(threads));
  auto runBatch = [&](int t) {
    const std::span<Member> batch = batches[static_cast<std::size_t>(t)];
    benchmark::DoNotOptimize(eemc::updateCrowd(batch, clip().frameTime).updated);
    double& iterations = tallies[static_cast<std::size_t>(t)].iterations;
    for (const Member& m : batch) iterations += m.controller->lastFrame().ik.spineIterations;
  };
  std::barrier start(threads), done(threads);
  std::atomic<bool> stop{false};
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t)
    workers.emplace_back([&, t] {
      for (;;) {
        start.arrive_and_wait();
        if (stop.load(std::memory_order_relaxed)) return;
        runBatch(t);
        done.arrive_and_wait();
      }
    });
  std::size_t f = 100;
  for (auto _ : state) {
    const eemc::Pose& next = poses[f++ % poses.size()];
    std::copy(next.translations.begin(), next.translations.end(), in.translations.begin());
    std::copy(next.rotations.begin(), next.rotations.end(), in.rotations.begin());
    start.arrive_and_wait();
    runBatch(0);
    done.arrive_and_wait();
  }
  stop.store(true, std::memory_order_relaxed);
  start.arrive_and_wait();
  for (std::thread& w : workers) w.join();
  double iterations = 0.0;
  for (const Tally& t : tallies) iterations += t.iterations;
  state.SetItemsProcessed(state.iterations() * n);
  state.SetLabel(std::to_string(threads) + " threads, mean spine iterations " +
                 std::to_string(iterations / static_cast<double>(state.iterations() * n)).substr(0, 4));
}
BENCHMARK(BM_CrowdThreads)->Args({1000, 1})->Args({1000, 2})->Unit(benchmark::kMillisecond)->Iterations(20)->UseRealTime();

// A crowd of 1,000 siblings all given a new target in one frame: BM_CrowdSwitch its first (the crowd
// walks unedited), BM_CrowdSwitchEdit another (the crowd shows Sad and switches to Happy, then back).
// One iteration is the switch and every frame until each character's edit has arrived and blended in.
// Counters: the steady frame before the switch and after it (medians of 10), the slowest frame in
// between, and worst_over_steady, the slowest over the larger steady frame (a first target ends at a
// dearer steady frame than it starts from); steady_worst_over_steady, the slowest of as many frames
// again after the switch over the same, is what the machine's own noise gives a frame with nothing
// switching. Arg 1: the crowd's SynthesisBudget in microseconds per frame
// (0: none, each character runs a stage per frame).
void runCrowdSwitch(benchmark::State& state, bool fromAnEdit) {
  if (!models()) {
    state.SkipWithError("models/eemc-models.json not loadable");
    return;
  }
  using Clock = std::chrono::steady_clock;
  using Controller = eemc::EmotionController<eemc::Skeleton>;
  const int n = static_cast<int>(state.range(0));
  const int budgetMicroseconds = static_cast<int>(state.range(1));
  eemc::SynthesisBudget budget(std::max(1, budgetMicroseconds));
  eemc::ControllerSettings settings;
  if (budgetMicroseconds > 0) settings.synthesisBudget = &budget;
  auto prototype = Controller::create(clip().skeleton, models(), settings).value();
  std::vector<Controller> start;
  start.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    start.push_back(editedController(60 + i % 30, &prototype, fromAnEdit));
    (void)start.back().finishSynthesis();  // the warm-up's own request, whatever the budget left of it
    start.back().completeTransition();
  }
  std::vector<Controller> crowd = start;
  const std::vector<eemc::Pose> poses = clip().poses();
  eemc::Pose out(clip().skeleton.jointCount());
  std::size_t f = 100;
  auto frame = [&] {
    const auto t0 = Clock::now();
    budget.newFrame();
    const eemc::Pose& in = poses[f++ % poses.size()];
    for (auto& c : crowd) benchmark::DoNotOptimize(c.update(in, clip().frameTime, out).ok());
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  };
  auto steadyFrame = [&] {
    std::vector<double> t;
    for (int k = 0; k < 10; ++k) t.push_back(frame());
    std::nth_element(t.begin(), t.begin() + 5, t.end());
    return t[5];
  };
  auto settled = [&] {
    for (const auto& c : crowd)
      if (c.synthesisStatus() == eemc::SynthesisStatus::kInProgress || c.lastFrame().blend < 1.0) return false;
    return true;
  };
  const eemc::Pad targets[2] = {eemc::findEmotionPreset("Happy")->pad, eemc::findEmotionPreset("Sad")->pad};
  double before = 0.0, after = 0.0, worst = 0.0, steadyWorst = 0.0, switchFrames = 0.0;
  int switches = 0;
  for (auto _ : state) {
    if (!fromAnEdit) crowd = start;  // each iteration from the unedited crowd
    before = std::max(before, steadyFrame());
    for (auto& c : crowd) (void)c.setTargetPAD(targets[switches % 2]);
    ++switches;
    int frames = 0;
    do {
      worst = std::max(worst, frame());
      ++frames;
    } while (!settled() && frames < 100000);
    switchFrames = std::max(switchFrames, static_cast<double>(frames));
    after = std::max(after, steadyFrame());
    // The machine's own noise: the slowest of as many frames again with nothing switching.
    for (int k = 0; k < frames; ++k) steadyWorst = std::max(steadyWorst, frame());
  }
  state.counters["steady_before_ms"] = before;
  state.counters["steady_after_ms"] = after;
  state.counters["worst_ms"] = worst;
  state.counters["worst_over_steady"] = worst / std::max(before, after);
  state.counters["steady_worst_over_steady"] = steadyWorst / std::max(before, after);
  state.counters["frames_to_settle"] = switchFrames;
  state.SetLabel(budgetMicroseconds > 0 ? std::to_string(budgetMicroseconds) + " us of synthesis per frame" : "no synthesis budget");
}
void BM_CrowdSwitch(benchmark::State& state) { runCrowdSwitch(state, false); }
void BM_CrowdSwitchEdit(benchmark::State& state) { runCrowdSwitch(state, true); }
BENCHMARK(BM_CrowdSwitch)->Args({1000, 0})->Args({1000, 300})->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_CrowdSwitchEdit)->Args({1000, 0})->Args({1000, 300})->Unit(benchmark::kMillisecond)->Iterations(2);

// The same on captured motion: a neutral dataset walk (../shared, or $EEMC_DATA), edited toward the
// six test emotions.
const std::optional<eemc::BvhClip>& capturedWalk() {
  static const std::optional<eemc::BvhClip> c = []() -> std::optional<eemc::BvhClip> {
    auto clip = eemc::readBvhFile(eemc_bench::capturedWalkPath());
    if (!clip) return std::nullopt;
    return std::move(clip).value();
  }();
  return c;
}

// Has seen the clip once, shows the emotion's edit fully blended, and is `phase` frames into its loop.
eemc::EmotionController<eemc::Skeleton> capturedController(int emotion) {
  const eemc::BvhClip& walk = *capturedWalk();
  auto ctl = eemc::EmotionController<eemc::Skeleton>::create(walk.skeleton, models()).value();
  eemc::Pose in(walk.skeleton.jointCount()), out(walk.skeleton.jointCount());
  for (int f = 0; f < walk.frameCount; ++f) {
    walk.poseInto(f, in);
    (void)ctl.update(in, walk.frameTime, out);
  }
  (void)ctl.setTargetPAD(eemc::findEmotionPreset(eemc::kTestEmotions[emotion]).value().pad);
  (void)ctl.finishSynthesis();
  ctl.completeTransition();
  return ctl;
}

void BM_ControllerFrameCaptured(benchmark::State& state) {
  if (!models()) {
    state.SkipWithError("models/eemc-models.json not loadable");
    return;
  }
  if (!capturedWalk()) {
    state.SkipWithError("dataset-1_walk_normal_001.bvh not found (set EEMC_DATA)");
    return;
  }
  const eemc::BvhClip& walk = *capturedWalk();
  const int emotion = static_cast<int>(state.range(0));
  auto ctl = capturedController(emotion);
  const std::vector<eemc::Pose> poses = walk.poses();
  eemc::Pose out(walk.skeleton.jointCount());
  std::size_t f = 0;
  double iterations = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ctl.update(poses[f++ % poses.size()], walk.frameTime, out).ok());
    iterations += ctl.lastFrame().ik.spineIterations;
  }
  state.SetLabel(std::string(eemc::kTestEmotions[emotion]) + ", mean spine iterations " +
                 std::to_string(iterations / static_cast<double>(state.iterations())).substr(0, 4));
}
BENCHMARK(BM_ControllerFrameCaptured)->DenseRange(0, 5)->Unit(benchmark::kMicrosecond);

void BM_CrowdCaptured(benchmark::State& state) {
  if (!models()) {
    state.SkipWithError("models/eemc-models.json not loadable");
    return;
  }
  if (!capturedWalk()) {
    state.SkipWithError("dataset-1_walk_normal_001.bvh not found (set EEMC_DATA)");
    return;
  }
  const eemc::BvhClip& walk = *capturedWalk();
  const int n = static_cast<int>(state.range(0));
  std::vector<eemc::EmotionController<eemc::Skeleton>> prepared;
  for (int e = 0; e < 6; ++e) prepared.push_back(capturedController(e));
  std::vector<eemc::EmotionController<eemc::Skeleton>> crowd;
  crowd.reserve(n);
  eemc::Pose in(walk.skeleton.jointCount()), out(walk.skeleton.jointCount());
  for (int i = 0; i < n; ++i) {
    crowd.push_back(prepared[i % 6]);
    for (int f = 0; f < i % 30; ++f) {  // spread the keyframe phases
      walk.poseInto(f, in);
      (void)crowd.back().update(in, walk.frameTime, out);
    }
  }
  const std::vector<eemc::Pose> poses = walk.poses();
  std::size_t f = 30;
  for (auto _ : state) {
    const eemc::Pose& at = poses[f++ % poses.size()];
    for (auto& c : crowd) benchmark::DoNotOptimize(c.update(at, walk.frameTime, out).ok());
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.SetLabel("six test emotions");
}
BENCHMARK(BM_CrowdCaptured)->Arg(1000)->Unit(benchmark::kMillisecond)->Iterations(20);

}  // namespace
