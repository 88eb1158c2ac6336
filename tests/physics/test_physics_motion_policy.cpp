// Motion policies: the MLP residual policy adds its outputs to the reference joints; wrong shapes are
// refused with the expected sizes.
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/io/mlp_json.hpp>
#include <eemc/physics/motion_policy.hpp>
#include <eemc/physics/physics_simulation.hpp>

#include "support/constant_mlp.hpp"
#include "support/shared_data.hpp"
#include "support/shipped_models.hpp"

using namespace eemc;
using namespace eemc::physics;
using eemc::test::constantMlp;
using eemc::test::readSharedClip;

TEST_CASE("Physics: the MLP residual policy adds its outputs to the reference joints", "[physics][mlp]") {
  const BvhClip clip = readSharedClip();
  auto ref = LoopedReference<Skeleton>::create(clip);
  auto h = PhysicsHumanoid<Skeleton>::create(clip.skeleton, ref->clipPoses());
  REQUIRE(h.ok());
  const PhysicsHumanoid<Skeleton>& H = **h;
  std::vector<double> bias(kActionSize, 0.0);
  bias[9] = 0.3;  // left knee (action index 9: chest 0-2, neck 3-5, l hip 6-8, l knee 9)
  bias[0] = 0.1;  // chest, x of its exp map
  auto mlp = eemc::parseMlp(constantMlp(kObservationSize, kActionSize, bias), "fixture");
  REQUIRE(mlp.ok());
  auto policy = MlpResidualPolicy<Skeleton>::create(std::move(mlp).value(), H);
  REQUIRE(policy.ok());
  Pose reference = ref->clipPoses()[80], target(reference.jointCount());
  PolicyContext<Skeleton> pc{H, 0.0, 0.25, reference};
  REQUIRE((*policy)->act(pc, target).ok());
  CHECK((*policy)->lastObservation()[0] == 0.25);
  LinkTargets tr, tt;
  H.targetsFromPose(reference, tr);
  H.targetsFromPose(target, tt);
  CHECK(tt.hingeAngle[4] - tr.hingeAngle[4] == Approx(0.3).margin(1e-6));
  const Quat dq = glm::conjugate(physics::detail::fromBt(tr.jointQuat[1])) * physics::detail::fromBt(tt.jointQuat[1]);
  const Vec3 r = physics::detail::logQuat(dq);
  CHECK(r.x == Approx(0.1).margin(1e-5));
  CHECK(r.y == Approx(0.0).margin(1e-5));
  CHECK(tt.hingeAngle[7] == Approx(tr.hingeAngle[7]).margin(1e-9));  // right knee untouched
  // Zero output: the MLP policy reproduces reference tracking exactly.
  auto zero = eemc::parseMlp(constantMlp(kObservationSize, kActionSize, std::vector<double>(kActionSize, 0.0)), "zero");
  auto p0 = MlpResidualPolicy<Skeleton>::create(std::move(zero).value(), H);
  Pose t0(reference.jointCount());
  REQUIRE((*p0)->act(pc, t0).ok());
  LinkTargets tz;
  H.targetsFromPose(t0, tz);
  for (std::size_t l : kActionLinks) CHECK(physics::detail::rotationAngle(tz.relative[l], tr.relative[l]) < 1e-6);
}

TEST_CASE("Physics: MLP policies of the wrong shape are refused with the expected sizes", "[physics][mlp][errors]") {
  const BvhClip clip = readSharedClip();
  auto ref = LoopedReference<Skeleton>::create(clip);
  auto h = PhysicsHumanoid<Skeleton>::create(clip.skeleton, ref->clipPoses());
  REQUIRE(h.ok());
  auto bad = eemc::parseMlp(constantMlp(10, kActionSize, std::vector<double>(kActionSize, 0.0)), "bad.json");
  REQUIRE(bad.ok());
  auto p = MlpResidualPolicy<Skeleton>::create(std::move(bad).value(), **h, "bad.json");
  REQUIRE_FALSE(p.ok());
  CHECK_THAT(p.error().message, Catch::Contains("197") && Catch::Contains("28") && Catch::Contains("10 -> 28"));
}
