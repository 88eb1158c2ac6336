// The stable (implicit) PD servo: a pose held at the original's gains without explosion.

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/physics/physics_simulation.hpp>
#include <eemc/physics/stable_pd.hpp>

#include "support/shared_data.hpp"
#include "support/shipped_models.hpp"

using namespace eemc;
using namespace eemc::physics;
using eemc::test::readSharedClip;

TEST_CASE("Physics: stable PD holds a pose at the original's gains (no explosion, small error)", "[physics]") {
  const BvhClip clip = readSharedClip();
  auto ref = LoopedReference<Skeleton>::create(clip);
  PhysicsSettings ps;
  auto h = PhysicsHumanoid<Skeleton>::create(clip.skeleton, ref->clipPoses(), ps);
  REQUIRE(h.ok());
  PhysicsHumanoid<Skeleton>& H = **h;
  const Pose& p = ref->clipPoses()[0];
  H.resetToPose(p, p, clip.frameTime);
  LinkTargets t;
  H.targetsFromPose(p, t);
  H.setTargets(t);
  RoleFrames f;
  for (int i = 0; i < 600; ++i) (void)H.substep();  // 1 s
  H.simulatedFrames(f);
  double err = 0;
  for (std::size_t l : kActionLinks) err += physics::detail::rotationAngle(glm::conjugate(f.rot[kLinkParents[l]]) * f.rot[l], t.relative[l]);
  CHECK(radToDeg(err / kActionLinks.size()) < 5.0);
  CHECK(std::isfinite(f.pos[0].y));
  CHECK(H.pelvisHeight() > 0.8 * H.standingPelvisHeight());
}
