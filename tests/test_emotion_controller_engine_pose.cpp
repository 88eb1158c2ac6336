// EmotionController on an engine's own poses: float (x, y, z, w) transforms through the traits and SoA
// blocks through a reader and writer, against the double path; the delta output; per-joint weights;
// the tempo as root motion. Each at every level of detail, on a left-handed rig, without allocating.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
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

// An engine's rig: float storage throughout, quaternions (x, y, z, w), left-handed, Z up, centimetres
// (made from the sample walk's skeleton with every bone frame turned, test_rigs.hpp).
struct FloatRig {
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<std::array<float, 3>> offsets;
  std::vector<std::array<float, 4>> rests;  // x y z w
  RoleMap roles{};
};

// One joint's local transform as the engine keeps it (an FTransform-like struct: the scale is the
// engine's and EEMC leaves it alone).
struct EngineTransform {
  float rotation[4];  // x y z w
  float translation[3];
  float scale[3];
};

}  // namespace

template <>
struct eemc::SkeletonTraits<FloatRig> {
  static int jointCount(const FloatRig& r) { return static_cast<int>(r.parents.size()); }
  static int parent(const FloatRig& r, int j) { return r.parents[static_cast<std::size_t>(j)]; }
  static Vec3 restOffset(const FloatRig& r, int j) {
    const auto& o = r.offsets[static_cast<std::size_t>(j)];
    return {o[0], o[1], o[2]};
  }
  static Quat restRotation(const FloatRig& r, int j) {
    const auto& q = r.rests[static_cast<std::size_t>(j)];
    return Quat(q[3], q[0], q[1], q[2]);
  }
  static int roleJoint(const FloatRig& r, Role role) { return r.roles[index(role)]; }
  static Axis upAxis(const FloatRig&) { return Axis::kZ; }
  static double metresPerUnit(const FloatRig&) { return 0.01; }
  static Handedness handedness(const FloatRig&) { return Handedness::kLeft; }
  static std::string jointName(const FloatRig& r, int j) { return r.names[static_cast<std::size_t>(j)]; }

  using LocalTransform = EngineTransform;
  static Vec3 localTranslation(const EngineTransform& t) { return {t.translation[0], t.translation[1], t.translation[2]}; }
  static Quat localRotation(const EngineTransform& t) { return Quat(t.rotation[3], t.rotation[0], t.rotation[1], t.rotation[2]); }
  static void setLocal(EngineTransform& t, const Vec3& p, const Quat& q) {
    t.translation[0] = static_cast<float>(p.x), t.translation[1] = static_cast<float>(p.y), t.translation[2] = static_cast<float>(p.z);
    t.rotation[0] = static_cast<float>(q.x), t.rotation[1] = static_cast<float>(q.y), t.rotation[2] = static_cast<float>(q.z);
    t.rotation[3] = static_cast<float>(q.w);
  }
};
static_assert(DeclaresLocalTransform<FloatRig>);
static_assert(!DeclaresLocalTransform<test::TestRig>);

namespace {

using FloatController = EmotionController<FloatRig>;
using DoubleController = EmotionController<test::TestRig>;

// ozz-style SoA blocks of four joints, read and written through the concepts.
struct SoaTransform {
  float tx[4], ty[4], tz[4];
  float qx[4], qy[4], qz[4], qw[4];
};
struct SoaReader {
  std::span<const SoaTransform> blocks;
  int joints = 0;
  int jointCount() const { return joints; }
  Vec3 translation(int j) const {
    const SoaTransform& b = blocks[static_cast<std::size_t>(j / 4)];
    const int l = j % 4;
    return {b.tx[l], b.ty[l], b.tz[l]};
  }
  Quat rotation(int j) const {
    const SoaTransform& b = blocks[static_cast<std::size_t>(j / 4)];
    const int l = j % 4;
    return Quat(b.qw[l], b.qx[l], b.qy[l], b.qz[l]);
  }
};
struct SoaWriter {
  std::span<SoaTransform> blocks;
  int joints = 0;
  int jointCount() const { return joints; }
  void set(int j, const Vec3& t, const Quat& q) const {
    SoaTransform& b = blocks[static_cast<std::size_t>(j / 4)];
    const int l = j % 4;
    b.tx[l] = static_cast<float>(t.x), b.ty[l] = static_cast<float>(t.y), b.tz[l] = static_cast<float>(t.z);
    b.qx[l] = static_cast<float>(q.x), b.qy[l] = static_cast<float>(q.y), b.qz[l] = static_cast<float>(q.z), b.qw[l] = static_cast<float>(q.w);
  }
};
static_assert(PoseReader<SoaReader> && PoseWriter<SoaWriter>);

BvhClip engineTestWalk() {
  SampleWalkOptions o;
  o.seconds = 12.0;
  return makeSampleWalk(o);
}

// The sample walk on the float rig, and the same rig and poses in double (the floats widened), so the
// two paths see the same numbers.
struct Rigs {
  BvhClip walk = engineTestWalk();
  test::RigConversion conv = test::convertRig(walk.skeleton, Axis::kZ, 0.01, 11u, Handedness::kLeft);
  FloatRig floats;
  test::TestRig doubles;
  Rigs() {
    const test::TestRig& r = conv.rig;
    floats.names = r.names;
    floats.parents = r.parents;
    floats.roles = r.roles;
    for (int j = 0; j < r.jointCount(); ++j) {
      const Vec3 o = r.offsets[static_cast<std::size_t>(j)];
      const Quat q = r.rests[static_cast<std::size_t>(j)];
      floats.offsets.push_back({static_cast<float>(o.x), static_cast<float>(o.y), static_cast<float>(o.z)});
      floats.rests.push_back({static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(q.z), static_cast<float>(q.w)});
    }
    doubles = r;
    for (int j = 0; j < r.jointCount(); ++j) {
      doubles.offsets[static_cast<std::size_t>(j)] = SkeletonTraits<FloatRig>::restOffset(floats, j);
      doubles.rests[static_cast<std::size_t>(j)] = SkeletonTraits<FloatRig>::restRotation(floats, j);
    }
  }
  int joints() const { return walk.skeleton.jointCount(); }
  // Frame f as the engine's transforms (scale 1) and as the widened double pose.
  void frame(int f, std::vector<EngineTransform>& engine, Pose& widened) const {
    const Pose native = test::toRig(conv, walk.pose(f));
    for (std::size_t j = 0; j < engine.size(); ++j) {
      EngineTransform& e = engine[j];
      SkeletonTraits<FloatRig>::setLocal(e, native.translations[j], native.rotations[j]);
      e.scale[0] = e.scale[1] = e.scale[2] = 1.0f;
      widened.translations[j] = SkeletonTraits<FloatRig>::localTranslation(e);
      widened.rotations[j] = SkeletonTraits<FloatRig>::localRotation(e);
    }
  }
};

const Rigs& rigs() {
  static const Rigs r;
  return r;
}

// Sad from frame 20; kMiddle from 90, kFar from 140 (far frames between refreshes), kFull again at 230.
void script(auto& ctl, int f) {
  if (f == 20) REQUIRE(ctl.setTargetPAD(-0.6f, -0.4f, -0.3f).ok());
  if (f == 90) REQUIRE(ctl.setDetailLevel(DetailLevel::kMiddle).ok());
  if (f == 140) REQUIRE(ctl.setDetailLevel(DetailLevel::kFar, 3).ok());
  if (f == 230) REQUIRE(ctl.setDetailLevel(DetailLevel::kFull).ok());
}
constexpr int kWalkFrames = 270;

// A transform whose scale the engine set (EEMC writes the rest).
constexpr EngineTransform kScaled{{0, 0, 0, 1}, {0, 0, 0}, {1, 1, 1}};
// The rotation and translation alike, bit for bit.
bool sameJoint(const EngineTransform& a, const EngineTransform& b) {
  return std::memcmp(a.rotation, b.rotation, sizeof a.rotation) == 0 && std::memcmp(a.translation, b.translation, sizeof a.translation) == 0;
}

double largest(const Vec3& v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); }
double largest(const Quat& q) { return std::max({std::abs(q.w), std::abs(q.x), std::abs(q.y), std::abs(q.z)}); }
// The same rotation either sign.
double rotationGap(const Quat& a, const Quat& b) { return std::min(largest(a - b), largest(a + b)); }

}  // namespace

TEST_CASE("Engine poses: float (x, y, z, w) transforms through the traits give the double path's pose, at every level", "[controller][engine]") {
  const Rigs& r = rigs();
  FloatController floats = FloatController::create(r.floats, test::shippedModels()).value();
  FloatController soa = FloatController::create(r.floats, test::shippedModels()).value();
  DoubleController doubles = DoubleController::create(r.doubles, test::shippedModels()).value();
  const int n = r.joints();
  const auto un = static_cast<std::size_t>(n);
  std::vector<EngineTransform> in(un), out(un, kScaled);
  std::vector<SoaTransform> soaIn((un + 3) / 4), soaOut((un + 3) / 4);
  Pose widened(n), expected(n);
  double translationGap = 0.0, rotationGapMax = 0.0, edit = 0.0;
  int layered = 0, soaDiffers = 0;
  for (int f = 0; f < kWalkFrames; ++f) {
    script(floats, f);
    script(soa, f);
    script(doubles, f);
    r.frame(f, in, widened);
    // The same pose in SoA blocks, for the reader and writer.
    for (int j = 0; j < n; ++j)
      SoaWriter{soaIn, n}.set(j, widened.translations[static_cast<std::size_t>(j)], widened.rotations[static_cast<std::size_t>(j)]);
    REQUIRE(floats.update(in, r.walk.frameTime, out).ok());
    REQUIRE(soa.update(SoaReader{soaIn, n}, r.walk.frameTime, SoaWriter{soaOut, n}).ok());
    REQUIRE(doubles.update(widened, r.walk.frameTime, expected).ok());
    layered += floats.lastFrame().layered ? 1 : 0;
    const SoaReader soaShown{soaOut, n};
    for (int j = 0; j < n; ++j) {
      const auto k = static_cast<std::size_t>(j);
      const Vec3 t = SkeletonTraits<FloatRig>::localTranslation(out[k]);
      const Quat q = SkeletonTraits<FloatRig>::localRotation(out[k]);
      translationGap = std::max(translationGap, largest(t - expected.translations[k]));
      rotationGapMax = std::max(rotationGapMax, rotationGap(q, expected.rotations[k]));
      edit = std::max(edit, rotationGap(expected.rotations[k], widened.rotations[k]));
      soaDiffers += (soaShown.translation(j) == t && soaShown.rotation(j) == q) ? 0 : 1;
      CHECK(out[k].scale[0] == 1.0f);  // the engine's own field, untouched
    }
  }
  INFO("float vs double: translations " << translationGap << " cm, rotation components " << rotationGapMax << "; largest edit " << edit);
  CHECK(layered > 40);           // far frames, served by the cache, are in the comparison
  CHECK(edit > 0.05);            // and an edit is on screen
  CHECK(translationGap < 1e-4);  // float rounding of centimetres (a root near 100 cm: 4e-6)
  CHECK(rotationGapMax < 1e-6);
  CHECK(soaDiffers == 0);  // SoA blocks through a reader and writer: the same floats
}

TEST_CASE("Engine poses: the delta output applied to the input is the edited pose, at every level", "[controller][engine][delta]") {
  SECTION("the bundled skeleton, double") {
    const BvhClip walk = engineTestWalk();
    auto pose = EmotionController<Skeleton>::create(walk.skeleton, test::shippedModels()).value();
    auto delta = pose;  // the same state: only what it writes differs
    REQUIRE(delta.setPoseOutput(PoseOutput::kDelta).ok());
    CHECK(delta.poseOutput() == PoseOutput::kDelta);
    Pose in(walk.skeleton.jointCount()), shown(in.jointCount()), d(in.jointCount());
    double gap = 0.0, size = 0.0;
    for (int f = 0; f < kWalkFrames; ++f) {
      script(pose, f);
      script(delta, f);
      walk.poseInto(f, in);
      const double dt = f == 200 ? 0.0 : walk.frameTime;  // a pause while far is held either way
      REQUIRE(pose.update(in, dt, shown).ok());
      REQUIRE(delta.update(in, dt, d).ok());
      for (std::size_t j = 0; j < in.rotations.size(); ++j) {
        gap = std::max(gap, rotationGap(d.rotations[j] * in.rotations[j], shown.rotations[j]));
        gap = std::max(gap, largest(in.translations[j] + d.translations[j] - shown.translations[j]));
        size = std::max(size, rotationGap(d.rotations[j], Quat(1, 0, 0, 0)));
      }
    }
    INFO("largest gap " << gap << ", largest delta " << size);
    CHECK(gap < 1e-12);
    CHECK(size > 0.05);
  }
  SECTION("the float rig, left-handed") {
    const Rigs& r = rigs();
    FloatController pose = FloatController::create(r.floats, test::shippedModels()).value();
    FloatController delta = pose;
    REQUIRE(delta.setPoseOutput(PoseOutput::kDelta).ok());
    const auto un = static_cast<std::size_t>(r.joints());
    std::vector<EngineTransform> in(un), shown(un), d(un);
    Pose widened(r.joints());
    double gap = 0.0, size = 0.0;
    for (int f = 0; f < kWalkFrames; ++f) {
      script(pose, f);
      script(delta, f);
      r.frame(f, in, widened);
      REQUIRE(pose.update(in, r.walk.frameTime, shown).ok());
      REQUIRE(delta.update(in, r.walk.frameTime, d).ok());
      using T = SkeletonTraits<FloatRig>;
      for (std::size_t j = 0; j < un; ++j) {
        gap = std::max(gap, rotationGap(T::localRotation(d[j]) * T::localRotation(in[j]), T::localRotation(shown[j])));
        gap = std::max(gap, largest(T::localTranslation(in[j]) + T::localTranslation(d[j]) - T::localTranslation(shown[j])) / 100.0);
        size = std::max(size, rotationGap(T::localRotation(d[j]), Quat(1, 0, 0, 0)));
      }
    }
    INFO("largest gap " << gap << ", largest delta " << size);
    CHECK(gap < 1e-6);  // float rounding of the delta and of the product
    CHECK(size > 0.05);
  }
  SECTION("a refused pose writes no change; a refused dt the last pose's delta over this input") {
    const BvhClip walk = engineTestWalk();
    auto ctl = EmotionController<Skeleton>::create(walk.skeleton, test::shippedModels()).value();
    REQUIRE(ctl.setPoseOutput(PoseOutput::kDelta).ok());
    CHECK_FALSE(ctl.setPoseOutput(static_cast<PoseOutput>(7)).ok());
    Pose in(walk.skeleton.jointCount()), d(in.jointCount());
    for (int f = 0; f < 80; ++f) {
      script(ctl, f);
      walk.poseInto(f, in);
      REQUIRE(ctl.update(in, walk.frameTime, d).ok());
    }
    Pose bad = in;
    bad.rotations[3].x = std::nan("");
    CHECK_FALSE(ctl.update(bad, walk.frameTime, d).ok());
    for (std::size_t j = 0; j < in.rotations.size(); ++j) CHECK((d.rotations[j] == Quat(1, 0, 0, 0) && d.translations[j] == Vec3(0.0)));
    CHECK_FALSE(ctl.update(in, -1.0, d).ok());
    double size = 0.0;
    for (const Quat& q : d.rotations) size = std::max(size, rotationGap(q, Quat(1, 0, 0, 0)));
    CHECK(size > 0.01);
  }
}

TEST_CASE("Engine poses: per-joint weights: 0 keeps the input's joint, 1 the edit, a half lies between", "[controller][engine][mask]") {
  const Rigs& r = rigs();
  FloatController full = FloatController::create(r.floats, test::shippedModels()).value();
  FloatController masked = full;
  const int n = r.joints();
  const auto un = static_cast<std::size_t>(n);
  // The left leg off, the left arm at half, the rest fully edited.
  const int hip = r.floats.roles[index(Role::kLeftHip)], knee = r.floats.roles[index(Role::kLeftKnee)];
  const int shoulder = r.floats.roles[index(Role::kLeftShoulder)], elbow = r.floats.roles[index(Role::kLeftElbow)];
  std::vector<float> weights(un, 1.0f);
  weights[static_cast<std::size_t>(hip)] = weights[static_cast<std::size_t>(knee)] = 0.0f;
  weights[static_cast<std::size_t>(shoulder)] = weights[static_cast<std::size_t>(elbow)] = 0.5f;
  REQUIRE(masked.setJointWeights(weights).ok());
  CHECK(masked.jointWeights().size() == un);
  std::vector<EngineTransform> in(un), a(un), b(un);
  Pose widened(n);
  using T = SkeletonTraits<FloatRig>;
  int maskedDiffer = 0, fullDiffer = 0, halfChecked = 0;
  double halfError = 0.0;
  for (int f = 0; f < kWalkFrames; ++f) {
    script(full, f);
    script(masked, f);
    r.frame(f, in, widened);
    REQUIRE(full.update(in, r.walk.frameTime, a).ok());
    REQUIRE(masked.update(in, r.walk.frameTime, b).ok());
    for (int j = 0; j < n; ++j) {
      const auto k = static_cast<std::size_t>(j);
      if (weights[k] == 0.0f) maskedDiffer += sameJoint(in[k], b[k]) ? 0 : 1;
      if (weights[k] == 1.0f) fullDiffer += sameJoint(a[k], b[k]) ? 0 : 1;
      if (weights[k] == 0.5f) {
        // Half the way: half the edit's angle from the input, the translation halfway.
        const Quat i = T::localRotation(in[k]), e = T::localRotation(a[k]), h = T::localRotation(b[k]);
        const double angle = 2.0 * std::acos(std::min(1.0, std::abs(glm::dot(i, e))));
        if (angle < 0.02) continue;
        ++halfChecked;
        const double toHalf = 2.0 * std::acos(std::min(1.0, std::abs(glm::dot(i, h))));
        const double fromHalf = 2.0 * std::acos(std::min(1.0, std::abs(glm::dot(h, e))));
        halfError = std::max({halfError, std::abs(toHalf - 0.5 * angle), std::abs(fromHalf - 0.5 * angle)});
        const Vec3 mid = 0.5 * (T::localTranslation(in[k]) + T::localTranslation(a[k]));
        halfError = std::max(halfError, largest(T::localTranslation(b[k]) - mid) / 100.0);
      }
    }
  }
  CHECK(maskedDiffer == 0);
  CHECK(fullDiffer == 0);
  CHECK(halfChecked > 50);
  CHECK(halfError < 1e-3);  // float rounding of acos near small angles
  // Cleared, the controller writes the full edit again.
  masked.clearJointWeights();
  CHECK(masked.jointWeights().empty());
  REQUIRE(full.update(in, r.walk.frameTime, a).ok());
  REQUIRE(masked.update(in, r.walk.frameTime, b).ok());
  CHECK(std::memcmp(a.data(), b.data(), un * sizeof(EngineTransform)) == 0);
}

TEST_CASE("Engine poses: bad joint weights are refused, naming the joint, and change nothing", "[controller][engine][mask][errors]") {
  const Rigs& r = rigs();
  FloatController ctl = FloatController::create(r.floats, test::shippedModels()).value();
  const auto un = static_cast<std::size_t>(r.joints());
  std::vector<float> good(un, 0.25f);
  REQUIRE(ctl.setJointWeights(good).ok());
  std::vector<float> shorter(un - 1, 1.0f);
  CHECK_THAT(ctl.setJointWeights(shorter).error().message,
             Catch::Contains(std::to_string(un - 1) + " weights for a skeleton of " + std::to_string(un) + " joints"));
  for (const float bad : {-0.1f, 1.5f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    std::vector<float> w(un, 1.0f);
    w[5] = bad;
    const Status st = ctl.setJointWeights(w);
    REQUIRE_FALSE(st.ok());
    CHECK_THAT(st.error().message, Catch::Contains("joint 5 '" + r.floats.names[5] + "' has weight"));
    CHECK_THAT(st.error().message, Catch::Contains("finite and in [0, 1]"));
  }
  REQUIRE(ctl.jointWeights().size() == un);
  CHECK(std::all_of(ctl.jointWeights().begin(), ctl.jointWeights().end(), [](float w) { return w == 0.25f; }));
  FloatController moved = std::move(ctl);
  CHECK_THAT(ctl.setJointWeights(good).error().message, Catch::Contains("moved from"));
  CHECK_THAT(ctl.setPoseOutput(PoseOutput::kDelta).error().message, Catch::Contains("moved from"));
  CHECK(moved.sibling().jointWeights().empty());  // configuration of this character, not of the rig
  // The output's size is checked like the pose's.
  std::vector<EngineTransform> in(un), out(un - 1);
  Pose widened(r.joints());
  r.frame(0, in, widened);
  CHECK_THAT(moved.update(in, r.walk.frameTime, out).error().message, Catch::Contains("the output must have one entry per joint"));
  in[2].rotation[3] = 2.0f;
  out.resize(un);
  CHECK_THAT(moved.update(in, r.walk.frameTime, out).error().message, Catch::Contains("joint 2 rotation is not a unit quaternion"));
}

TEST_CASE("Engine poses: the suggested tempo as root motion", "[controller][engine][root]") {
  const BvhClip walk = engineTestWalk();
  auto ctl = EmotionController<Skeleton>::create(walk.skeleton, test::shippedModels()).value();
  Pose in(walk.skeleton.jointCount()), out(in.jointCount());
  Vec3 lastRoot(0.0);
  double scaleSeen = 1.0;
  for (int f = 0; f < 200; ++f) {
    if (f == 20) REQUIRE(ctl.setTargetPAD(-0.6f, -0.4f, -0.3f).ok());  // Sad: slower
    walk.poseInto(f, in);
    REQUIRE(ctl.update(in, walk.frameTime, out).ok());
    const TempoSuggestion& t = ctl.suggestedTempo();
    CHECK(ctl.rootMotionScale(false) == t.speedScale);
    CHECK(ctl.rootMotionScale(true) == Approx(t.speedScale / t.playbackRate));
    Vec3 step = f == 0 ? Vec3(0.0) : in.translations[0] - lastRoot;
    step.y = 0.0;  // the sample walk is Y up: the bob stays in the pose
    CHECK(glm::length(ctl.rootDisplacement(false) - step * t.speedScale) < 1e-12);
    CHECK(glm::length(ctl.rootDisplacement(true) - step * (t.speedScale / t.playbackRate)) < 1e-12);
    lastRoot = in.translations[0];
    scaleSeen = ctl.rootMotionScale(false);
  }
  CHECK(scaleSeen < 0.95);                                  // Sad walks slower
  CHECK(glm::length(ctl.rootDisplacement(false)) > 0.001);  // and the walk does move
  REQUIRE(ctl.update(in, 0.0, out).ok());                   // a pause: no motion
  CHECK(ctl.rootDisplacement(false) == Vec3(0.0));
  walk.poseInto(201, in);
  REQUIRE(ctl.update(in, walk.frameTime, out).ok());
  CHECK(glm::length(ctl.rootDisplacement(false)) > 0.0);
  ctl.resetStream();  // a jump of the input's root (a loop's wrap)
  walk.poseInto(0, in);
  REQUIRE(ctl.update(in, walk.frameTime, out).ok());
  CHECK(ctl.rootDisplacement(false) == Vec3(0.0));
}

TEST_CASE("Engine poses: no frame allocates, float poses, delta and weights, at every level", "[controller][engine][alloc]") {
  const Rigs& r = rigs();
  FloatController ctl = FloatController::create(r.floats, test::shippedModels()).value();
  const auto un = static_cast<std::size_t>(r.joints());
  std::vector<float> weights(un, 0.5f);
  REQUIRE(ctl.setJointWeights(weights).ok());
  std::vector<EngineTransform> in(un), out(un);
  Pose widened(r.joints());
  for (int f = 0; f < 60; ++f) {
    script(ctl, f);
    r.frame(f, in, widened);
    REQUIRE(ctl.update(in, r.walk.frameTime, out).ok());
  }
  // The frames' inputs made beforehand: the test's own conversion allocates.
  std::vector<std::vector<EngineTransform>> frames;
  for (int f = 60; f < kWalkFrames; ++f) {
    r.frame(f, in, widened);
    frames.push_back(in);
  }
  eemc_test::NoAllocationScope scope;
  for (int f = 60; f < kWalkFrames; ++f) {
    script(ctl, f);
    if (f == 150) REQUIRE(ctl.setPoseOutput(PoseOutput::kDelta).ok());
    if (f == 180) REQUIRE(ctl.setJointWeights(weights).ok());  // set again: the storage is reused
    REQUIRE(ctl.update(frames[static_cast<std::size_t>(f - 60)], f == 200 ? 0.0 : r.walk.frameTime, out).ok());
  }
  CHECK(scope.allocations() == 0);
}

TEST_CASE("Engine poses: weights and output mode are configuration; a restored state continues bit for bit under them",
          "[controller][engine][state]") {
  const Rigs& r = rigs();
  auto make = [&] {
    FloatController c = FloatController::create(r.floats, test::shippedModels()).value();
    std::vector<float> weights(static_cast<std::size_t>(r.joints()), 0.75f);
    REQUIRE(c.setJointWeights(weights).ok());
    REQUIRE(c.setPoseOutput(PoseOutput::kDelta).ok());
    return c;
  };
  FloatController saver = make(), restored = make();
  const auto un = static_cast<std::size_t>(r.joints());
  std::vector<EngineTransform> in(un), a(un), b(un);
  Pose widened(r.joints());
  for (int f = 0; f < 150; ++f) {
    script(saver, f);
    r.frame(f, in, widened);
    REQUIRE(saver.update(in, r.walk.frameTime, a).ok());
  }
  std::vector<std::byte> blob(saver.stateSize());
  REQUIRE(saver.saveState(blob).ok());
  REQUIRE(restored.restoreState(blob).ok());
  CHECK(restored.jointWeights().size() == un);  // as set on it, not from the blob
  int differing = 0;
  for (int f = 150; f < kWalkFrames; ++f) {
    script(saver, f);
    script(restored, f);
    r.frame(f, in, widened);
    REQUIRE(saver.update(in, r.walk.frameTime, a).ok());
    REQUIRE(restored.update(in, r.walk.frameTime, b).ok());
    differing += std::memcmp(a.data(), b.data(), un * sizeof(EngineTransform)) == 0 ? 0 : 1;
    differing += saver.rootDisplacement(true) == restored.rootDisplacement(true) ? 0 : 1;
  }
  CHECK(differing == 0);
}
