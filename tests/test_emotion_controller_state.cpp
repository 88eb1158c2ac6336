// EmotionController::saveState / restoreState: a controller restored from a blob continues exactly as
// the one that saved it (mid-synthesis, mid-transition, with its tuning), without allocating; damaged
// and foreign blobs are refused by name and change nothing.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/emotion_controller.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/no_allocation_scope.hpp"
#include "support/shipped_models.hpp"
#include "support/test_rigs.hpp"

using namespace eemc;

namespace {

using Controller = EmotionController<Skeleton>;
using Blob = std::vector<std::byte>;

ControllerSettings readingBaseline() {
  ControllerSettings s;
  s.classifyBaseline = true;  // the baseline's classifier is state too
  return s;
}

struct Run {
  BvhClip clip = makeSampleWalk();
  Controller ctl;
  Pose in, out;
  explicit Run(ControllerSettings settings = readingBaseline(), std::shared_ptr<const ModelBundle> models = test::shippedModels())
      : ctl(Controller::create(clip.skeleton, std::move(models), settings).value()),
        in(clip.skeleton.jointCount()),
        out(clip.skeleton.jointCount()) {}
  void frame(int f) {
    clip.poseInto(f % clip.frameCount, in);
    REQUIRE(ctl.update(in, clip.frameTime, out).ok());
  }
};

// What a game sees after a frame: the pose, bit for bit, and every reading.
struct Seen {
  Pose pose;
  Classification shown, baseline;
  Pad clipFinal, baselineClipFinal;
  TempoSuggestion tempo;
  RuleCoefficients coefficients{};
  double effort = 0.0, blend = 0.0, phase = 0.0;
  bool edited = false;
  int spineIterations = 0;
  SynthesisStatus synthesis = SynthesisStatus::kIdle;
};

bool sameBits(const Pose& a, const Pose& b) {
  return a.translations.size() == b.translations.size() && a.rotations.size() == b.rotations.size() &&
         std::memcmp(a.translations.data(), b.translations.data(), a.translations.size() * sizeof(Vec3)) == 0 &&
         std::memcmp(a.rotations.data(), b.rotations.data(), a.rotations.size() * sizeof(Quat)) == 0;
}
bool sameReading(const Classification& a, const Classification& b) {
  return a.live == b.live && a.nearest.label == b.nearest.label && a.status == b.status && a.keyframes == b.keyframes &&
         a.labelMargin == b.labelMargin && a.spread == b.spread && a.sure == b.sure && a.stableLabel == b.stableLabel && a.stableSure == b.stableSure;
}
bool same(const Seen& a, const Seen& b) {
  return sameBits(a.pose, b.pose) && sameReading(a.shown, b.shown) && sameReading(a.baseline, b.baseline) && a.clipFinal == b.clipFinal &&
         a.baselineClipFinal == b.baselineClipFinal && a.tempo.playbackRate == b.tempo.playbackRate && a.tempo.speedScale == b.tempo.speedScale &&
         a.tempo.stepLengthScale == b.tempo.stepLengthScale && a.coefficients == b.coefficients && a.effort == b.effort && a.blend == b.blend &&
         a.phase == b.phase && a.edited == b.edited && a.spineIterations == b.spineIterations && a.synthesis == b.synthesis;
}

// The game's requests: a target, a second one while the first blends in, then back to the baseline.
template <class C>
void script(C& c, int f) {
  if (f == 40) REQUIRE(c.setTargetPAD(0.6f, 0.5f, 0.3f).ok());
  if (f == 130) REQUIRE(c.setTargetPAD(-0.6f, -0.4f, -0.3f).ok());
  if (f == 230) c.clearTarget();
}

// Frames [from, from + count) with the script, and what each showed.
std::vector<Seen> play(Run& r, int from, int count) {
  std::vector<Seen> seen;
  for (int f = from; f < from + count; ++f) {
    script(r.ctl, f);
    r.frame(f);
    Seen s;
    s.pose = r.out;
    s.shown = r.ctl.classify();
    s.baseline = r.ctl.baselineClassification();
    s.clipFinal = r.ctl.clipFinal();
    s.baselineClipFinal = r.ctl.baselineClipFinal();
    s.tempo = r.ctl.suggestedTempo();
    s.coefficients = r.ctl.coefficients();
    s.effort = r.ctl.effort();
    s.blend = r.ctl.lastFrame().blend;
    s.phase = r.ctl.gaitPhase().phase;
    s.edited = r.ctl.lastFrame().edited;
    s.spineIterations = r.ctl.lastFrame().ik.spineIterations;
    s.synthesis = r.ctl.synthesisStatus();
    seen.push_back(std::move(s));
  }
  return seen;
}

int firstDifference(const std::vector<Seen>& a, const std::vector<Seen>& b) {
  if (a.size() != b.size()) return 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!same(a[i], b[i])) return static_cast<int>(i);
  return -1;
}

template <class C>
Blob save(const C& c) {
  Blob blob(c.stateSize());
  const Status st = c.saveState(blob);
  INFO((st.ok() ? std::string() : st.error().message));
  REQUIRE(st.ok());
  return blob;
}

std::uint64_t word(const Blob& b, std::size_t at) {
  std::uint64_t x = 0;
  for (std::size_t i = 0; i < 8; ++i) x |= static_cast<std::uint64_t>(std::to_integer<unsigned>(b[at + i])) << (8 * i);
  return x;
}
void setWord(Blob& b, std::size_t at, std::uint64_t x) {
  for (std::size_t i = 0; i < 8; ++i) b[at + i] = static_cast<std::byte>((x >> (8 * i)) & 0xff);
}
// A forger's blob: the checksum made to match whatever the bytes now say.
void reseal(Blob& b) {
  const std::size_t payload = static_cast<std::size_t>(word(b, 16));
  const std::span<const std::byte> all(b);
  setWord(b, 48, detail::fnv1a(all.subspan(Controller::kStateHeaderBytes, payload), detail::fnv1a(all.first(48))));
}

std::string refusal(Controller& c, std::span<const std::byte> blob) {
  const Status st = c.restoreState(blob);
  REQUIRE_FALSE(st.ok());
  CHECK(st.error().code == ErrorCode::kInvalidArgument);
  CHECK_THAT(st.error().message, Catch::StartsWith("EmotionController::restoreState: "));
  return st.error().message;
}

}  // namespace

TEST_CASE("Controller state: a restored controller continues bit for bit (mid-synthesis, mid-transition, fading edits)", "[controller][state]") {
  // 44: the first edit's stages are running; 55: it is blending in; 141: the second edit blends in
  // over the first, which fades out; 235: back to the baseline, both fading.
  const int saveAt = GENERATE(44, 55, 141, 235);
  CAPTURE(saveAt);
  Run saver;
  play(saver, 0, saveAt);
  if (saveAt == 44) REQUIRE(saver.ctl.synthesisStatus() == SynthesisStatus::kInProgress);
  if (saveAt == 55 || saveAt == 141) {
    REQUIRE(saver.ctl.lastFrame().blend > 0.0);
    REQUIRE(saver.ctl.lastFrame().blend < 1.0);
  }
  const Blob blob = save(saver.ctl);
  const std::vector<Seen> expected = play(saver, saveAt, 300 - saveAt);

  Run restored;
  REQUIRE(restored.ctl.restoreState(blob).ok());
  CHECK(save(restored.ctl) == blob);  // everything saved was taken
  const std::vector<Seen> got = play(restored, saveAt, 300 - saveAt);
  CHECK(firstDifference(expected, got) == -1);

  // The state is what makes it so: a fresh controller shown the same frames shows something else.
  Run fresh;
  CHECK(firstDifference(expected, play(fresh, saveAt, 300 - saveAt)) != -1);
}

TEST_CASE("Controller state: the tuning a game set travels with the state", "[controller][state]") {
  Run saver;
  REQUIRE(saver.ctl.setIntensity(0.7).ok());
  REQUIRE(saver.ctl.setTransitionTime(1.25).ok());
  REQUIRE(saver.ctl.setIkIterationLimit(2).ok());
  saver.ctl.setCalibration(NeutralCalibration{Pad{0.05f, -0.1f, 0.02f}});
  play(saver, 0, 60);
  const Blob blob = save(saver.ctl);
  const std::vector<Seen> expected = play(saver, 60, 150);

  // Created with other values of the two settings a game tunes at run time: the state's win.
  ControllerSettings other = readingBaseline();
  other.intensity = 0.2;
  other.transitionSeconds = 3.0;
  Run restored(other);
  REQUIRE(restored.ctl.restoreState(blob).ok());
  CHECK(restored.ctl.settings().intensity == 0.7);
  CHECK(restored.ctl.settings().transitionSeconds == 1.25);
  CHECK(restored.ctl.ikIterationLimit() == 2);
  CHECK(firstDifference(expected, play(restored, 60, 150)) == -1);
}

TEST_CASE("Controller state: rewinding one controller, and restoring into a sibling", "[controller][state]") {
  Run a;
  play(a, 0, 70);
  const Blob blob = save(a.ctl);
  const std::vector<Seen> first = play(a, 70, 90);
  REQUIRE(a.ctl.restoreState(blob).ok());
  CHECK(firstDifference(first, play(a, 70, 90)) == -1);

  Run b;
  b.ctl = a.ctl.sibling();  // shares a's IK tables: the same configuration
  REQUIRE(b.ctl.restoreState(blob).ok());
  CHECK(firstDifference(first, play(b, 70, 90)) == -1);
}

TEST_CASE("Controller state: saving and restoring allocate nothing", "[controller][state][alloc]") {
  Run a, b;
  play(a, 0, 50);  // mid-synthesis: the largest state
  play(b, 0, 10);
  CHECK(a.ctl.stateSize() == b.ctl.stateSize());  // one buffer size per configuration, target or none
  Blob blob(a.ctl.stateSize());
  {
    eemc_test::NoAllocationScope scope;
    const std::size_t size = a.ctl.stateSize();
    REQUIRE(size == blob.size());
    REQUIRE(a.ctl.saveState(blob).ok());
    REQUIRE(b.ctl.restoreState(blob).ok());
    CHECK(scope.allocations() == 0);
  }
}

TEST_CASE("Controller state: a damaged blob is refused by name and changes nothing", "[controller][state][errors]") {
  Run saver, target;
  play(saver, 0, 50);
  play(target, 0, 20);
  const Blob good = save(saver.ctl);
  const Blob before = save(target.ctl);
  const std::span<const std::byte> all(good);

  CHECK_THAT(refusal(target.ctl, all.first(good.size() - 1)), Catch::Contains("truncated: ") && Catch::Contains("the header says 56 + "));
  CHECK_THAT(refusal(target.ctl, all.first(30)), Catch::Contains("truncated: 30 bytes, shorter than the 56-byte header"));
  CHECK_THAT(refusal(target.ctl, all.first(0)), Catch::Contains("truncated: 0 bytes"));
  Blob b = good;
  b[3] ^= std::byte{0x20};
  CHECK_THAT(refusal(target.ctl, b), Catch::Contains("not a saved EmotionController state (wrong magic)"));
  b = good;
  setWord(b, 8, Controller::kStateFormatVersion + 1);
  CHECK_THAT(refusal(target.ctl, b), Catch::Contains("format version " + std::to_string(Controller::kStateFormatVersion + 1) +
                                                      "; this build reads version " + std::to_string(Controller::kStateFormatVersion) + " only"));
  b = good;
  b[good.size() / 2] ^= std::byte{1};
  CHECK_THAT(refusal(target.ctl, b), Catch::Contains("checksum mismatch: the state is damaged"));
  b = good;
  b[48] ^= std::byte{1};  // the checksum itself
  CHECK_THAT(refusal(target.ctl, b), Catch::Contains("checksum mismatch"));
  // Forged: checksums that hold over bytes that do not.
  b = good;
  const double two = 2.0;  // the intensity, the payload's first word
  std::uint64_t bits = 0;
  std::memcpy(&bits, &two, 8);
  setWord(b, Controller::kStateHeaderBytes, bits);
  reseal(b);
  CHECK_THAT(refusal(target.ctl, b), Catch::Contains("damaged: the intensity is out of [0, 1]"));
  b = good;
  setWord(b, 16, word(good, 16) - 8);  // the header claims less payload than the state needs
  reseal(b);
  CHECK_THAT(refusal(target.ctl, b), Catch::Contains("damaged: the state ends early"));
  b = good;
  b.resize(good.size() + 8);
  setWord(b, 16, word(good, 16) + 8);  // ... or more
  reseal(b);
  CHECK_THAT(refusal(target.ctl, b), Catch::Contains("damaged: ") && Catch::Contains("bytes of state, its contents"));

  CHECK(save(target.ctl) == before);  // every refusal left it as it was
  // Bytes after a good blob are the caller's buffer, not part of it.
  b = good;
  b.resize(good.size() + 100, std::byte{0x77});
  CHECK(target.ctl.restoreState(b).ok());
}

TEST_CASE("Controller state: a blob from another configuration is refused by what differs", "[controller][state][errors]") {
  Run saver;
  play(saver, 0, 50);
  const Blob blob = save(saver.ctl);

  ControllerSettings noBaseline = readingBaseline();
  noBaseline.classifyBaseline = false;
  ControllerSettings noEffort = readingBaseline();
  noEffort.synthesis.fitEffort = false;
  ControllerSettings stiffer = readingBaseline();
  stiffer.ik.arms.maxFlexion = 2.0;
  for (const ControllerSettings& s : {noBaseline, noEffort, stiffer}) {
    Run other(s);
    CHECK_THAT(refusal(other.ctl, blob), Catch::Contains("saved with other ControllerSettings"));
  }

  auto withoutLayer = std::make_shared<ModelBundle>(*test::shippedModels());
  withoutLayer->setExpressionLayer(std::nullopt);
  Run otherModels(readingBaseline(), withoutLayer);
  CHECK_THAT(refusal(otherModels.ctl, blob), Catch::Contains("saved with another model bundle"));

  // The same rig with one bone 1 % longer.
  const BvhClip walk = makeSampleWalk();
  std::vector<JointDesc> joints;
  for (int j = 0; j < walk.skeleton.jointCount(); ++j) joints.push_back(walk.skeleton.joint(j));
  REQUIRE(glm::length(joints[1].restOffset) > 0.0);
  joints[1].restOffset *= 1.01;
  auto longer = Skeleton::create(joints, walk.skeleton.canonicalFrame());
  REQUIRE(longer.ok());
  auto onLonger = Controller::create(*longer, test::shippedModels(), readingBaseline());
  REQUIRE(onLonger.ok());
  CHECK_THAT(refusal(*onLonger, blob), Catch::Contains("saved for another skeleton"));

  // The same rig built again elsewhere is the same rig.
  auto again = Controller::create(walk.skeleton, test::shippedModels(), readingBaseline());
  REQUIRE(again.ok());
  CHECK(again->restoreState(blob).ok());
}

TEST_CASE("Controller state: a moved-from controller neither saves nor restores", "[controller][state][errors]") {
  Run a;
  play(a, 0, 10);
  const Blob blob = save(a.ctl);
  Controller b = std::move(a.ctl);
  CHECK(a.ctl.stateSize() == 0);
  Blob out(blob.size());
  const Status saved = a.ctl.saveState(out);
  REQUIRE_FALSE(saved.ok());
  CHECK_THAT(saved.error().message, Catch::Contains("EmotionController::saveState: this controller was moved from"));
  CHECK_THAT(refusal(a.ctl, blob), Catch::Contains("moved from"));
  CHECK(b.restoreState(blob).ok());
  // A buffer too small is an error that names both sizes, and nothing is written past it.
  Blob small(blob.size() - 1);
  const Status st = b.saveState(small);
  REQUIRE_FALSE(st.ok());
  CHECK_THAT(st.error().message,
             Catch::Contains("the buffer holds " + std::to_string(small.size()) + " bytes, the state needs " + std::to_string(blob.size())));
}

TEST_CASE("Controller state: a left-handed Z-up rig, seen through its mirror, continues bit for bit too", "[controller][state]") {
  const BvhClip walk = makeSampleWalk();
  const test::RigConversion conv = test::convertRig(walk.skeleton, Axis::kZ, 0.0254, 7u, Handedness::kLeft);
  using RigController = EmotionController<test::TestRig>;
  auto make = [&] { return RigController::create(conv.rig, test::shippedModels(), readingBaseline()).value(); };
  RigController saver = make(), restored = make();
  REQUIRE(saver.ikSolver().jointCount() == walk.skeleton.jointCount());
  Pose in(walk.skeleton.jointCount()), out(walk.skeleton.jointCount()), out2(walk.skeleton.jointCount());
  auto frame = [&](RigController& c, int f, Pose& o) {
    walk.poseInto(f % walk.frameCount, in);
    const Pose native = test::toRig(conv, in);
    REQUIRE(c.update(native, walk.frameTime, o).ok());
  };
  for (int f = 0; f < 45; ++f) {
    script(saver, f);
    frame(saver, f, out);
  }
  const Blob blob = save(saver);
  REQUIRE(restored.restoreState(blob).ok());
  int differing = 0;
  for (int f = 45; f < 200; ++f) {
    script(saver, f);
    script(restored, f);
    frame(saver, f, out);
    frame(restored, f, out2);
    differing += sameBits(out, out2) ? 0 : 1;
  }
  CHECK(differing == 0);
  CHECK(sameReading(saver.classify(), restored.classify()));
  CHECK(conv.mirrorAxis >= 0);      // the mirror is in the path
  CHECK(saver.lastFrame().edited);  // and an edit is on screen
}
