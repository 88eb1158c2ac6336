// EmotionController's levels of detail (DetailLevel): what each level runs, that switching between
// them mid-walk never pops, that no frame at any level allocates, and that a saved state carries the
// level.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/emotion_controller.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/no_allocation_scope.hpp"
#include "support/shipped_models.hpp"

using namespace eemc;

namespace {

using Controller = EmotionController<Skeleton>;
constexpr int kFar = Controller::kFarRefreshFrames;

// Long enough that no test here reaches the loop's jump back to the start.
BvhClip longWalk() {
  SampleWalkOptions o;
  o.seconds = 30.0;
  return makeSampleWalk(o);
}

struct LevelRun {
  BvhClip clip = longWalk();
  Controller ctl;
  Pose in, out;
  std::vector<Vec3> world;
  std::vector<Quat> worldRot;
  explicit LevelRun(ControllerSettings settings = {})
      : ctl(Controller::create(clip.skeleton, test::shippedModels(), settings).value()),
        in(clip.skeleton.jointCount()),
        out(clip.skeleton.jointCount()),
        world(static_cast<std::size_t>(clip.skeleton.jointCount())),
        worldRot(static_cast<std::size_t>(clip.skeleton.jointCount())) {}
  void frame(int f) {
    REQUIRE(f < clip.frameCount);
    clip.poseInto(f, in);
    REQUIRE(ctl.update(in, clip.frameTime, out).ok());
  }
  // World joint positions of the last output, metres.
  const std::vector<Vec3>& shownWorld() {
    forwardKinematics(clip.skeleton, out, world, worldRot);
    for (Vec3& p : world) p *= clip.skeleton.metresPerUnit();
    return world;
  }
};

// Frames [0, frames) of the sample walk shown Sad from frame 20; `levels(f)` may switch the level
// before frame f. Returns each frame's world joint positions.
template <class Levels>
std::vector<std::vector<Vec3>> walk(LevelRun& r, int frames, Levels&& levels, std::vector<std::vector<Vec3>>* input = nullptr) {
  std::vector<std::vector<Vec3>> shown;
  for (int f = 0; f < frames; ++f) {
    if (f == 20) REQUIRE(r.ctl.setTargetPAD(-0.6f, -0.4f, -0.3f).ok());
    levels(f);
    r.frame(f);
    shown.push_back(r.shownWorld());
    if (input) {
      forwardKinematics(r.clip.skeleton, r.in, r.world, r.worldRot);
      for (Vec3& p : r.world) p *= r.clip.skeleton.metresPerUnit();
      input->push_back(r.world);
    }
  }
  return shown;
}

bool sameBits(const Pose& a, const Pose& b) {
  return std::memcmp(a.translations.data(), b.translations.data(), a.translations.size() * sizeof(Vec3)) == 0 &&
         std::memcmp(a.rotations.data(), b.rotations.data(), a.rotations.size() * sizeof(Quat)) == 0;
}

}  // namespace

TEST_CASE("Detail levels: switching mid-walk moves no joint more than a normal frame-to-frame step", "[controller][detail]") {
  constexpr int kFrames = 330;
  // Every switch, at assorted points of the stride and of the far interval: out of and back to each
  // level, slots other than 0, a level held for less than a far interval.
  auto schedule = [](Controller& c, int f, bool farAsMiddle) {
    auto set = [&](DetailLevel level, int slot = 0) {
      REQUIRE(c.setDetailLevel(farAsMiddle && level == DetailLevel::kFar ? DetailLevel::kMiddle : level, slot).ok());
    };
    if (f == 90) set(DetailLevel::kMiddle);
    if (f == 125) set(DetailLevel::kFar, 3);
    if (f == 170) set(DetailLevel::kFull);
    if (f == 200) set(DetailLevel::kFar, 5);
    if (f == 233) set(DetailLevel::kMiddle);
    if (f == 250) set(DetailLevel::kFar);
    if (f == 254) set(DetailLevel::kFull);
    if (f == 262) set(DetailLevel::kMiddle);
    if (f == 290) set(DetailLevel::kFull);
  };
  // Every run turns from Sad to Happy at frame 140, while the switched one is far.
  auto happyAt140 = [](Controller& c, int f) {
    if (f == 140) REQUIRE(c.setTargetPAD(0.8f, 0.5f, 0.15f).ok());
  };
  LevelRun reference, middleAll, switched, solvedEveryFrame;
  std::vector<std::vector<Vec3>> input;
  const auto normal = walk(
      reference, kFrames, [&](int f) { happyAt140(reference.ctl, f); }, &input);
  // kMiddle throughout (its fade over by frame 60): the normal steps of the level's own edit.
  const auto middleOnly = walk(middleAll, kFrames, [&](int f) {
    if (f == 20) REQUIRE(middleAll.ctl.setDetailLevel(DetailLevel::kMiddle).ok());
    happyAt140(middleAll.ctl, f);
  });
  std::vector<bool> far(kFrames, false);
  const auto shown = walk(switched, kFrames, [&](int f) {
    schedule(switched.ctl, f, false);
    happyAt140(switched.ctl, f);
    far[static_cast<std::size_t>(f)] = switched.ctl.detailLevel() == DetailLevel::kFar;
  });
  // The same switches with kMiddle for kFar: what the far level's cache stands for.
  const auto middle = walk(solvedEveryFrame, kFrames, [&](int f) {
    schedule(solvedEveryFrame.ctl, f, true);
    happyAt140(solvedEveryFrame.ctl, f);
  });
  CHECK(switched.ctl.detailLevel() == DetailLevel::kFull);
  const std::size_t joints = normal.front().size();
  // A joint's largest step between frames of the full-quality walk once the edit is in, and the
  // largest change of its edit (its step beyond the input's own) at full quality or at kMiddle.
  std::vector<double> largestStep(joints, 0.0), largestEditStep(joints, 0.0);
  auto editStep = [&](const std::vector<std::vector<Vec3>>& p, int f, std::size_t j) {
    return glm::length((p[f][j] - input[f][j]) - (p[f - 1][j] - input[f - 1][j]));
  };
  for (int f = 60; f < kFrames; ++f)
    for (std::size_t j = 0; j < joints; ++j) {
      largestStep[j] = std::max(largestStep[j], glm::length(normal[f][j] - normal[f - 1][j]));
      largestEditStep[j] = std::max({largestEditStep[j], editStep(normal, f, j), editStep(middleOnly, f, j)});
    }
  double worstRatio = 0.0, worstEditRatio = 0.0, levelsDiffer = 0.0, farFromMiddle = 0.0, farFromMiddleSum = 0.0;
  int farFrames = 0;
  for (int f = 60; f < kFrames; ++f) {
    double frameFromMiddle = 0.0;
    for (std::size_t j = 0; j < joints; ++j) {
      CAPTURE(f, j);
      const double step = glm::length(shown[f][j] - shown[f - 1][j]);
      CHECK(step <= 1.1 * largestStep[j] + 1e-4);
      CHECK(editStep(shown, f, j) <= 1.1 * largestEditStep[j] + 1e-4);
      worstRatio = std::max(worstRatio, step / (largestStep[j] + 1e-9));
      worstEditRatio = std::max(worstEditRatio, editStep(shown, f, j) / (largestEditStep[j] + 1e-9));
      levelsDiffer = std::max(levelsDiffer, glm::length(shown[f][j] - normal[f][j]));
      frameFromMiddle = std::max(frameFromMiddle, glm::length(shown[f][j] - middle[f][j]));
    }
    if (far[static_cast<std::size_t>(f)]) {
      farFromMiddle = std::max(farFromMiddle, frameFromMiddle);
      farFromMiddleSum += frameFromMiddle;
      ++farFrames;
    }
  }
  REQUIRE(farFrames > 50);
  WARN("worst step ratio " << worstRatio << ", worst edit-step ratio " << worstEditRatio << "; levels differ from full by up to " << levelsDiffer
                           << " m; far frames from the middle solve: up to " << farFromMiddle << " m, mean " << farFromMiddleSum / farFrames << " m");
  // The far cache stays within a few centimetres of the solve it stands for.
  CHECK(farFromMiddle < 0.03);
  CHECK(farFromMiddleSum / farFrames < 0.01);
  // The levels show different poses, so a switch without the fades would be seen.
  CHECK(levelsDiffer > 0.01);
}

TEST_CASE("Detail levels: what each level runs", "[controller][detail]") {
  LevelRun r;
  for (int f = 0; f < 120; ++f) {
    if (f == 20) REQUIRE(r.ctl.setTargetPAD(-0.6f, -0.4f, -0.3f).ok());
    r.frame(f);
  }
  REQUIRE(r.ctl.expressionActive());
  CHECK(r.ctl.detailLevel() == DetailLevel::kFull);
  CHECK(r.ctl.lastFrame().edited);
  const int keyframes = r.ctl.classify().keyframes;
  REQUIRE(keyframes > 0);

  SECTION("middle: the shown motion is not classified, and beside the layer the rules fade out") {
    const int recorded = r.ctl.baselineKeyframes();
    REQUIRE(recorded >= r.ctl.settings().synthesis.minBaselineKeyframes);
    REQUIRE(recorded < r.ctl.settings().synthesis.baselineCapacity);
    REQUIRE(r.ctl.setDetailLevel(DetailLevel::kMiddle).ok());
    for (int f = 120; f < 180; ++f) r.frame(f);
    CHECK(r.ctl.classify().keyframes == keyframes);
    CHECK(r.ctl.baselineKeyframes() == recorded);  // the fit's record pauses: the layer's edit does not use it
    CHECK_FALSE(r.ctl.lastFrame().edited);         // no solve
    CHECK_FALSE(r.ctl.lastFrame().layered);
    // The layer's edit is still shown.
    Pose unedited = r.in;
    std::vector<Vec3> a(unedited.jointCount()), b(unedited.jointCount());
    std::vector<Quat> ra(unedited.jointCount()), rb(unedited.jointCount());
    forwardKinematics(r.clip.skeleton, unedited, a, ra);
    forwardKinematics(r.clip.skeleton, r.out, b, rb);
    double edit = 0.0;
    for (std::size_t j = 0; j < a.size(); ++j) edit = std::max(edit, glm::length(a[j] - b[j]) * r.clip.skeleton.metresPerUnit());
    CHECK(edit > 0.02);
    // Back at full, the shown motion is classified again from fresh windows, and the record resumes.
    REQUIRE(r.ctl.setDetailLevel(DetailLevel::kFull).ok());
    for (int f = 180; f < 240; ++f) r.frame(f);
    CHECK(r.ctl.classify().keyframes > keyframes);
    CHECK(r.ctl.baselineKeyframes() > recorded);
    CHECK(r.ctl.lastFrame().edited);
  }
  SECTION("far: one solved frame in kFarRefreshFrames, the slot staggering them; synthesis still runs") {
    Controller other = r.ctl;
    REQUIRE(r.ctl.setDetailLevel(DetailLevel::kFar, 0).ok());
    REQUIRE(other.setDetailLevel(DetailLevel::kFar, 3).ok());
    std::vector<int> solvedR, solvedOther;
    Pose out(r.in.jointCount());
    const int end = 120 + 4 * kFar;
    for (int f = 120; f < end; ++f) {
      r.frame(f);
      REQUIRE(other.update(r.in, r.clip.frameTime, out).ok());
      if (!r.ctl.lastFrame().layered) {
        // A refresh advances by all the time since the last (8 frames at 30 fps: more than one frame's
        // 1/6 s cap), so the far character's clocks keep real time.
        if (!solvedR.empty() && f - solvedR.back() == kFar) CHECK(r.ctl.lastFrame().timeStep == Approx(kFar * r.clip.frameTime));
        solvedR.push_back(f);
      }
      if (!other.lastFrame().layered) solvedOther.push_back(f);
    }
    // From kFull the rules fade out first, a solve every frame for kDetailFadeSeconds; then a solve
    // every kFarRefreshFrames frames, the slot staggering them.
    auto consecutive = [](const std::vector<int>& solved) {
      std::size_t n = 1;
      while (n < solved.size() && solved[n] == solved[n - 1] + 1) ++n;
      return n;
    };
    REQUIRE(solvedR.size() >= 4);
    REQUIRE(solvedOther.size() >= 4);
    CHECK(solvedR[0] == 120);
    const std::size_t fadeR = consecutive(solvedR), fadeOther = consecutive(solvedOther);
    const auto fadeFrames = static_cast<std::size_t>(std::ceil(Controller::kDetailFadeSeconds / r.clip.frameTime - 1e-9));
    CHECK(fadeOther >= fadeFrames);
    CHECK(fadeOther <= fadeFrames + 2);
    REQUIRE(solvedR.size() > fadeR + 1);
    REQUIRE(solvedOther.size() > fadeOther + 1);
    for (std::size_t i = fadeR; i < solvedR.size(); ++i) CHECK(solvedR[i] - solvedR[i - 1] == kFar);
    CHECK(solvedOther[fadeOther] - solvedOther[fadeOther - 1] == 3 + 1);  // the first far solve waits out its slot
    for (std::size_t i = fadeOther + 1; i < solvedOther.size(); ++i) CHECK(solvedOther[i] - solvedOther[i - 1] == kFar);
    CHECK(((solvedOther[fadeOther] - solvedR[fadeR]) % kFar + kFar) % kFar == 3);
    CHECK(r.ctl.classify().keyframes == keyframes);
    // A new edit is synthesised while far; during its transition, and until the cache has refilled,
    // every frame solves; then far frames again.
    REQUIRE(r.ctl.setTargetPAD(0.8f, 0.5f, 0.15f).ok());
    REQUIRE(r.ctl.synthesisStatus() == SynthesisStatus::kInProgress);
    int firstSolvedRun = -1, lastSolvedRun = -1, layeredAfter = 0, arrivals = 0;
    for (int f = end; f < end + 150; ++f) {
      r.frame(f);
      const bool solved = !r.ctl.lastFrame().layered;
      // The frame the edit arrived on solves (a refresh) and starts the transition, not a frame later.
      if (r.ctl.synthesisStatus() == SynthesisStatus::kReady && firstSolvedRun < 0) {
        arrivals += 1;
        CHECK(solved);
        CHECK(r.ctl.lastFrame().blend > 0.0);
      }
      if (r.ctl.lastFrame().blend > 0.0 && r.ctl.lastFrame().blend < 1.0) {
        CHECK(solved);
        if (firstSolvedRun < 0) firstSolvedRun = f;
        lastSolvedRun = f;
      } else if (lastSolvedRun >= 0 && !solved) {
        ++layeredAfter;
      }
    }
    CHECK(r.ctl.synthesisStatus() == SynthesisStatus::kReady);  // the new edit arrived while far
    CHECK(arrivals == 1);
    CHECK(firstSolvedRun > end);
    CHECK(layeredAfter > 60);
    CHECK(r.ctl.classify().keyframes == keyframes);
  }
  SECTION("a pause at far holds the shown pose") {
    REQUIRE(r.ctl.setDetailLevel(DetailLevel::kFar).ok());
    for (int f = 120; f < 150 && !r.ctl.lastFrame().layered; ++f) r.frame(f);
    REQUIRE(r.ctl.lastFrame().layered);
    const Pose shown = r.out;
    REQUIRE(r.ctl.update(r.in, 0.0, r.out).ok());
    CHECK(r.ctl.lastFrame().held);
    CHECK(sameBits(shown, r.out));
  }
}

TEST_CASE("Detail levels: a classified baseline keeps its record below kFull", "[controller][detail]") {
  ControllerSettings settings;
  settings.classifyBaseline = true;
  LevelRun r(settings);
  for (int f = 0; f < 120; ++f) {
    if (f == 20) REQUIRE(r.ctl.setTargetPAD(-0.6f, -0.4f, -0.3f).ok());
    r.frame(f);
  }
  const int recorded = r.ctl.baselineKeyframes(), read = r.ctl.baselineClassification().keyframes;
  REQUIRE(recorded < r.ctl.settings().synthesis.baselineCapacity);
  REQUIRE(r.ctl.setDetailLevel(DetailLevel::kMiddle).ok());
  for (int f = 120; f < 180; ++f) r.frame(f);
  CHECK(r.ctl.baselineKeyframes() > recorded);
  CHECK(r.ctl.baselineClassification().keyframes > read);
}

TEST_CASE("Detail levels: a bad level or slot is refused and changes nothing", "[controller][detail][errors]") {
  LevelRun r;
  for (const int slot : {-1, kFar}) {
    const Status st = r.ctl.setDetailLevel(DetailLevel::kFar, slot);
    REQUIRE_FALSE(st.ok());
    CHECK_THAT(st.error().message, Catch::Contains("farSlot must be in [0, " + std::to_string(kFar - 1) + "]"));
  }
  CHECK_FALSE(r.ctl.setDetailLevel(static_cast<DetailLevel>(7)).ok());
  CHECK(r.ctl.detailLevel() == DetailLevel::kFull);
  Controller moved = std::move(r.ctl);
  CHECK_THAT(r.ctl.setDetailLevel(DetailLevel::kMiddle).error().message, Catch::Contains("moved from"));
  CHECK(moved.sibling().detailLevel() == DetailLevel::kFull);
}

TEST_CASE("Detail levels: no frame allocates, at any level or switch", "[controller][detail][alloc]") {
  LevelRun r;
  for (int f = 0; f < 60; ++f) r.frame(f);
  REQUIRE(r.ctl.setTargetPAD(0.8f, 0.5f, 0.15f).ok());
  eemc_test::NoAllocationScope scope;
  const DetailLevel order[] = {DetailLevel::kMiddle, DetailLevel::kFar,    DetailLevel::kFull,
                               DetailLevel::kFar,    DetailLevel::kMiddle, DetailLevel::kFull};
  for (int f = 60; f < 60 + 6 * 25; ++f) {
    if ((f - 60) % 25 == 0) REQUIRE(r.ctl.setDetailLevel(order[(f - 60) / 25], f % kFar).ok());
    if (f == 140) REQUIRE(r.ctl.setTargetPAD(-0.6f, 0.7f, -0.8f).ok());
    r.frame(f);
  }
  CHECK(scope.allocations() == 0);
}

TEST_CASE("Detail levels: a saved state carries the level and continues bit for bit", "[controller][detail][state]") {
  // Saved while far between refreshes (on a frame that sampled the gait phase and on one between),
  // and during the catch-up after far.
  const int saveAt = GENERATE(133, 134, 163);
  CAPTURE(saveAt);
  auto script = [](Controller& c, int f) {
    if (f == 20) REQUIRE(c.setTargetPAD(-0.6f, -0.4f, -0.3f).ok());
    if (f == 100) REQUIRE(c.setDetailLevel(DetailLevel::kFar, 2).ok());
    if (f == 140) REQUIRE(c.setTargetPAD(0.8f, 0.5f, 0.15f).ok());
    if (f == 160) REQUIRE(c.setDetailLevel(DetailLevel::kFull).ok());
  };
  LevelRun saver;
  for (int f = 0; f < saveAt; ++f) {
    script(saver.ctl, f);
    saver.frame(f);
  }
  if (saveAt < 160) REQUIRE(saver.ctl.lastFrame().layered);
  std::vector<std::byte> blob(saver.ctl.stateSize());
  REQUIRE(saver.ctl.saveState(blob).ok());
  std::vector<Pose> expected;
  for (int f = saveAt; f < 220; ++f) {
    script(saver.ctl, f);
    saver.frame(f);
    expected.push_back(saver.out);
  }
  LevelRun restored;
  REQUIRE(restored.ctl.restoreState(blob).ok());
  CHECK(restored.ctl.detailLevel() == (saveAt < 160 ? DetailLevel::kFar : DetailLevel::kFull));
  int differing = 0;
  for (int f = saveAt; f < 220; ++f) {
    script(restored.ctl, f);
    restored.frame(f);
    differing += sameBits(expected[static_cast<std::size_t>(f - saveAt)], restored.out) ? 0 : 1;
  }
  CHECK(differing == 0);
  // The state is what makes it so: a controller that was never far shows other poses.
  LevelRun never;
  int differs = 0;
  for (int f = 0; f < 220; ++f) {
    if (f == 20) REQUIRE(never.ctl.setTargetPAD(-0.6f, -0.4f, -0.3f).ok());
    if (f == 140) REQUIRE(never.ctl.setTargetPAD(0.8f, 0.5f, 0.15f).ok());
    never.frame(f);
    if (f >= saveAt) differs += sameBits(expected[static_cast<std::size_t>(f - saveAt)], never.out) ? 0 : 1;
  }
  CHECK(differs > 0);
}
