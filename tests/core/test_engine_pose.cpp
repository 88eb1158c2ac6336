// Engine poses: an engine's float (x, y, z, w) transforms read and written through the traits, EEMC's
// own spans as a reader and writer, and validatePose() on any storage.
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/core/engine_pose.hpp>
#include <eemc/core/right_handed_view.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/engine_rig.hpp"
#include "support/test_rigs.hpp"

using namespace eemc;

namespace {

// An FTransform-like joint: rotation (x, y, z, w), translation, scale, in float.
struct Xform {
  float q[4];
  float t[3];
  float s[3];
};
// The engine rig of support/engine_rig.hpp with its own transforms declared.
struct XformRig : test::EngineRig {};

}  // namespace

template <>
struct eemc::SkeletonTraits<XformRig> : eemc::SkeletonTraits<test::EngineRig> {
  using LocalTransform = Xform;
  static Vec3 localTranslation(const Xform& x) { return {x.t[0], x.t[1], x.t[2]}; }
  static Quat localRotation(const Xform& x) { return Quat(x.q[3], x.q[0], x.q[1], x.q[2]); }
  static void setLocal(Xform& x, const Vec3& t, const Quat& r) {
    x.t[0] = static_cast<float>(t.x), x.t[1] = static_cast<float>(t.y), x.t[2] = static_cast<float>(t.z);
    x.q[0] = static_cast<float>(r.x), x.q[1] = static_cast<float>(r.y), x.q[2] = static_cast<float>(r.z), x.q[3] = static_cast<float>(r.w);
  }
};
static_assert(DeclaresLocalTransform<XformRig>);
static_assert(!DeclaresLocalTransform<test::EngineRig>);
static_assert(PoseReader<PoseSpans> && PoseWriter<MutablePoseSpans>);
static_assert(PoseReader<TransformPoseReader<XformRig>> && PoseWriter<TransformPoseWriter<XformRig>>);
static_assert(!PoseReader<Pose> && !PoseWriter<PoseSpans>);

TEST_CASE("Engine poses: (x, y, z, w) float storage reads as Quat(w, x, y, z) and writes back in place", "[engine][pose]") {
  XformRig rig;
  static_cast<test::EngineRig&>(rig) = test::makeEngineRig();
  std::vector<Xform> pose(rig.bones.size(), Xform{{0, 0, 0, 1}, {0, 0, 0}, {2, 2, 2}});
  pose[3] = Xform{{0.5f, 0.5f, 0.5f, -0.5f}, {1, 2, 3}, {2, 2, 2}};
  const TransformPoseReader<XformRig> in{pose};
  CHECK(in.jointCount() == static_cast<int>(rig.bones.size()));
  CHECK(in.rotation(3) == Quat(-0.5, 0.5, 0.5, 0.5));  // w came last in memory
  CHECK(in.translation(3) == Vec3(1, 2, 3));
  const TransformPoseWriter<XformRig> out{pose};
  out.set(4, Vec3(0.25, 0.5, 4), Quat(0, 0, 1, 0));
  CHECK(pose[4].q[1] == 1.0f);
  CHECK(pose[4].q[3] == 0.0f);
  CHECK(pose[4].t[2] == 4.0f);
  CHECK(pose[4].s[0] == 2.0f);  // the engine's scale is left alone
  CHECK(validatePose(rig, in).ok());

  pose[6].q[0] = std::nanf("");
  CHECK_THAT(validatePose(rig, in).error().message, Catch::Contains("joint 6 rotation is not finite"));
  pose[6] = Xform{{0, 0, 0, 1.01f}, {0, 0, 0}, {1, 1, 1}};
  CHECK_THAT(validatePose(rig, in).error().message, Catch::Contains("joint 6 rotation is not a unit quaternion"));
  pose[6] = Xform{{0, 0, 0, 1}, {2e7f, 0, 0}, {1, 1, 1}};
  CHECK_THAT(validatePose(rig, in).error().message, Catch::Contains("joint 6 translation is beyond 1e7"));
  const TransformPoseReader<XformRig> shorter{std::span<const Xform>(pose).first(3)};
  CHECK_THAT(validatePose(rig, shorter).error().message, Catch::Contains("pose has 3 joints; skeleton has 16 joints"));
}

TEST_CASE("Engine poses: EEMC's own spans as a reader and writer; spans of two lengths are no pose", "[engine][pose]") {
  std::vector<Vec3> t(4, Vec3(1, 2, 3));
  std::vector<Quat> r(4, Quat(1, 0, 0, 0));
  const PoseSpans in{t, r};
  CHECK(in.jointCount() == 4);
  CHECK(in.translation(2) == Vec3(1, 2, 3));
  const MutablePoseSpans out{t, r};
  out.set(1, Vec3(4, 5, 6), Quat(0, 1, 0, 0));
  CHECK(t[1] == Vec3(4, 5, 6));
  CHECK(r[1] == Quat(0, 1, 0, 0));
  CHECK(PoseSpans{t, std::span<const Quat>(r).first(3)}.jointCount() == -1);
  CHECK(MutablePoseSpans{t, std::span<Quat>(r).first(3)}.jointCount() == -1);
  const test::EngineRig rig = test::makeEngineRig();
  CHECK_THAT(validatePose(rig, in).error().message, Catch::Contains("pose has 4 joints; skeleton has 16 joints"));
  CHECK_THAT(validatePose(rig, PoseSpans{t, std::span<const Quat>(r).first(3)}).error().message,
             Catch::Contains("translations and rotations of different counts"));
}

TEST_CASE("Engine poses: a joint converts as the whole pose does (RightHandedRig::convertJoint)", "[engine][pose][handedness]") {
  const BvhClip clip = makeSampleWalk();
  for (const Handedness hand : {Handedness::kLeft, Handedness::kRight}) {
    const test::RigConversion c = test::convertRig(clip.skeleton, Axis::kZ, 0.01, 5, hand);
    const RightHandedRig<test::TestRig> work(c.rig);
    CHECK(work.mirrors() == (hand == Handedness::kLeft));
    const Pose native = test::toRig(c, clip.pose(9));
    Pose whole(native.jointCount());
    work.convertPose(native, whole);
    int differing = 0, moved = 0;
    for (std::size_t j = 0; j < native.rotations.size(); ++j) {
      Vec3 t = native.translations[j];
      Quat q = native.rotations[j];
      work.convertJoint(t, q);
      differing += (t == whole.translations[j] && q == whole.rotations[j]) ? 0 : 1;
      moved += (t == native.translations[j] && q == native.rotations[j]) ? 0 : 1;
    }
    CHECK(differing == 0);
    CHECK((moved > 0) == work.mirrors());  // a left-handed rig's joints are mirrored, a right-handed one's kept
  }
}
