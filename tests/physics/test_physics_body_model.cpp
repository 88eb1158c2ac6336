// The physics body model: the link table, and the geometry fitted to reference link frames (pivots,
// scale and masses, ground, capsules, feet and hinges) on a synthetic body whose answers are known.
#include <array>
#include <optional>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/core/heading_frame.hpp>
#include <eemc/core/math.hpp>
#include <eemc/physics/body_model.hpp>

using namespace eemc;
using namespace eemc::physics;

namespace {

// A standing body facing +Z, left at +X (metres, in each link's parent frame; rest rotations identity).
const std::array<Vec3, kLinkCount> kOffsets = {Vec3(0, 1.0, 0),   Vec3(0, 0.25, 0),     Vec3(0, 0.25, 0),    Vec3(0.1, -0.05, 0), Vec3(0, -0.42, 0),
                                               Vec3(0, -0.40, 0), Vec3(-0.1, -0.05, 0), Vec3(0, -0.42, 0),   Vec3(0, -0.40, 0),   Vec3(0.18, 0.2, 0),
                                               Vec3(0, -0.28, 0), Vec3(0, -0.25, 0),    Vec3(-0.18, 0.2, 0), Vec3(0, -0.28, 0),   Vec3(0, -0.25, 0)};

// Link frames of the body with the given local rotations (forward kinematics over the link tree),
// lifted by `lift`.
RoleFrames framesWith(const std::array<Quat, kLinkCount>& local, double lift = 0.0) {
  RoleFrames fr;
  for (std::size_t l = 0; l < kLinkCount; ++l) {
    if (kLinkParents[l] < 0) {
      fr.rot[l] = local[l];
      fr.pos[l] = kOffsets[l] + Vec3(0, lift, 0);
      continue;
    }
    const std::size_t p = static_cast<std::size_t>(kLinkParents[l]);
    fr.rot[l] = fr.rot[p] * local[l];
    fr.pos[l] = fr.pos[p] + fr.rot[p] * kOffsets[l];
  }
  return fr;
}

// Three frames: knees bending 0, 0.5 and 1 rad about +X (the shin swings back), elbows the same.
std::vector<RoleFrames> bendingKnees(double lift = 0.0) {
  std::vector<RoleFrames> out;
  for (double a : {0.0, 0.5, 1.0}) {
    std::array<Quat, kLinkCount> local;
    local.fill(Quat(1, 0, 0, 0));
    for (std::size_t l : {4u, 7u, 10u, 13u}) local[l] = axisAngle(Vec3(1, 0, 0), a);
    out.push_back(framesWith(local, lift));
  }
  return out;
}

// The rig's joints beyond the link joints: none, or a head 0.2 m above and forward of the neck.
struct NoChildren {
  bool has(std::size_t) const { return false; }
  Vec3 at(std::size_t, std::size_t) const { return Vec3(0.0); }
};
struct HeadAndToes {
  const std::vector<RoleFrames>* fr;
  bool has(std::size_t l) const { return l == 2 || isFootLink(l); }
  Vec3 at(std::size_t l, std::size_t f) const {
    const RoleFrames& x = (*fr)[f];
    return x.pos[l] + x.rot[l] * (l == 2 ? Vec3(0, 0.2, 0.05) : Vec3(0, -0.06, 0.14));
  }
};

std::array<int, kLinkCount> someJoints() {
  std::array<int, kLinkCount> j{};
  for (std::size_t l = 0; l < kLinkCount; ++l) j[l] = static_cast<int>(10 + l);
  return j;
}

}  // namespace

TEST_CASE("Physics body model: the link table is a tree in parent-first order, with the original's masses", "[physics]") {
  double mass = 0;
  for (std::size_t l = 0; l < kLinkCount; ++l) {
    INFO("link " << l);
    mass += kSpecGains[l].mass;
    if (l == 0) {
      CHECK(kLinkParents[l] == -1);
      CHECK(kLinkKinds[l] == JointKind::kRoot);
    } else {
      CHECK(kLinkParents[l] >= 0);
      CHECK(static_cast<std::size_t>(kLinkParents[l]) < l);  // leg support sums subtrees relying on it
    }
    if (kLinkKinds[l] == JointKind::kFixed) CHECK(kSpecGains[l].kp == 0);
    CHECK(isFootLink(l) == (kLinkRoles[l] == Role::kLeftAnkle || kLinkRoles[l] == Role::kRightAnkle));
  }
  CHECK(mass == Approx(kSpecTotalMass));
  for (const auto& leg : kLegLinks) {
    CHECK(kLinkParents[leg[1]] == static_cast<int>(leg[0]));
    CHECK(kLinkParents[leg[2]] == static_cast<int>(leg[1]));
    CHECK(isFootLink(leg[2]));
  }
}

TEST_CASE("Physics body model: a capsule lies along its bone, centred on it, with a cylinder's inertia", "[physics]") {
  LinkModel m;
  m.mass = 2.0;
  const Vec3 from(0.1, 0, 0), to(0.1, 0, 0.4);
  fitCapsule(m, from, to, 0.05);
  CHECK(m.shape == LinkModel::Shape::kCapsule);
  CHECK(m.halfLength == Approx(0.2));
  CHECK(m.radius == 0.05);
  CHECK(glm::length(m.jointToBody * Vec3(0, 1, 0) - Vec3(0, 0, 1)) < 1e-12);  // the Bullet Y axis along the bone
  CHECK(glm::length(m.jointToBody * m.comInBody - 0.5 * (from + to)) < 1e-12);
  const double h = 0.4 + 0.05, r2 = 0.05 * 0.05;
  CHECK(m.inertia.x == Approx(2.0 * (3 * r2 + h * h) / 12.0));
  CHECK(m.inertia.y == Approx(2.0 * r2 / 2.0));
  // A bone of no length still gives a finite shape.
  LinkModel z;
  z.mass = 1.0;
  fitCapsule(z, Vec3(0.0), Vec3(0.0), 0.02);
  CHECK(std::isfinite(z.inertia.x));
  CHECK(z.halfLength > 0);
}

TEST_CASE("Physics body model: pivots, scale, masses and ground are fitted to the reference", "[physics]") {
  const std::vector<RoleFrames> fr = bendingKnees();
  PhysicsSettings settings;
  auto fit = fitBodyModel(someJoints(), fr, kReferenceBodyScale, settings, NoChildren{});
  REQUIRE(fit.ok());
  const BodyModel& b = *fit;
  for (std::size_t l = 0; l < kLinkCount; ++l) {
    INFO("link " << l);
    CHECK(b.links[l].joint == static_cast<int>(10 + l));
    CHECK(b.links[l].role == kLinkRoles[l]);
    CHECK(b.links[l].kind == kLinkKinds[l]);
    if (l > 0) CHECK(glm::length(b.links[l].pivotInParentJoint - kOffsets[l]) < 1e-12);
    // At the reference scale: the original's table as it is.
    CHECK(b.links[l].mass == Approx(kSpecGains[l].mass));
    CHECK(b.links[l].kp == Approx(kSpecGains[l].kp));
  }
  CHECK(b.totalMass == Approx(kSpecTotalMass));
  // The lowest ankle is 0.13 m up: the ground at 0 is plausible.
  CHECK(b.groundY == 0.0);
  CHECK(b.standingHeight == Approx(1.0));
  CHECK(b.lowestAnkle[0] == Approx(0.13));

  // Twice the size: eight times the mass, the gains by (M / 45) (L / L0)^2; gainScale on top.
  settings.gainScale = 0.5;
  auto big = fitBodyModel(someJoints(), fr, 2 * kReferenceBodyScale, settings, NoChildren{});
  REQUIRE(big.ok());
  CHECK(big->totalMass == Approx(8 * kSpecTotalMass));
  CHECK(big->links[1].kp == Approx(1000 * 8 * 4 * 0.5));
  // An explicit mass wins.
  settings.totalMass = 60.0;
  auto heavy = fitBodyModel(someJoints(), fr, kReferenceBodyScale, settings, NoChildren{});
  REQUIRE(heavy.ok());
  CHECK(heavy->totalMass == 60.0);
  CHECK(heavy->links[0].mass == Approx(6.0 * 60.0 / 45.0));
}

TEST_CASE("Physics body model: a reference off the ground gets its ground 0.08 L under the lowest ankle", "[physics]") {
  const std::vector<RoleFrames> fr = bendingKnees(2.0);
  auto fit = fitBodyModel(someJoints(), fr, kReferenceBodyScale, PhysicsSettings{}, NoChildren{});
  REQUIRE(fit.ok());
  CHECK(fit->groundY == Approx(2.13 - 0.08 * kReferenceBodyScale));
  CHECK(fit->standingHeight == Approx(3.0 - fit->groundY));
  // The foot box's sole lies on that ground in the frame where the ankle is lowest.
  const LinkModel& foot = fit->links[5];
  CHECK(foot.shape == LinkModel::Shape::kBox);
  const RoleFrames& lowest = fr[0];
  const Vec3 soleCentre = lowest.pos[5] + lowest.rot[5] * (foot.jointToBody * (foot.comInBody - Vec3(0, foot.halfExtents.y, 0)));
  CHECK(soleCentre.y == Approx(fit->groundY).margin(1e-9));
}

TEST_CASE("Physics body model: knee and elbow hinges bend about the reference's axis, limits at least [0, 150] deg", "[physics]") {
  auto fit = fitBodyModel(someJoints(), bendingKnees(), kReferenceBodyScale, PhysicsSettings{}, NoChildren{});
  REQUIRE(fit.ok());
  for (std::size_t l : {4u, 7u, 10u, 13u}) {
    INFO("link " << l);
    const LinkModel& m = fit->links[l];
    CHECK(m.kind == JointKind::kRevolute);
    // The fitted axis, in the joint's own frame, is +X: the way the reference bends.
    CHECK(glm::length(m.jointToBody * m.hingeAxis - Vec3(1, 0, 0)) < 1e-9);
    CHECK(m.hingeLo == Approx(-degToRad(10.0)));
    CHECK(m.hingeHi == Approx(degToRad(150.0)));
  }
  PhysicsSettings wide;
  wide.hingeMarginDeg = 30.0;
  auto w = fitBodyModel(someJoints(), bendingKnees(), kReferenceBodyScale, wide, NoChildren{});
  REQUIRE(w.ok());
  CHECK(w->links[4].hingeLo == Approx(-degToRad(30.0)));
}

TEST_CASE("Physics body model: the neck reaches toward the head and the feet toward the toes when the rig has them", "[physics]") {
  const std::vector<RoleFrames> fr = bendingKnees();
  auto plain = fitBodyModel(someJoints(), fr, kReferenceBodyScale, PhysicsSettings{}, NoChildren{});
  auto rich = fitBodyModel(someJoints(), fr, kReferenceBodyScale, PhysicsSettings{}, HeadAndToes{&fr});
  REQUIRE(plain.ok());
  REQUIRE(rich.ok());
  // No head: along chest -> neck (up); with one, toward it.
  CHECK(glm::length(plain->links[2].jointToBody * Vec3(0, 1, 0) - Vec3(0, 1, 0)) < 1e-9);
  CHECK(glm::length(rich->links[2].jointToBody * Vec3(0, 1, 0) - glm::normalize(Vec3(0, 0.2, 0.05))) < 1e-9);
  // The neck capsule is 0.30 L long either way.
  CHECK(2 * rich->links[2].halfLength == Approx(0.30 * kReferenceBodyScale));
  // Toes 0.14 m ahead: the box reaches 0.05 L past them; without toes, 0.15 L ahead along the heading.
  const double L = kReferenceBodyScale;
  CHECK(2 * rich->links[5].halfExtents.x == Approx(0.07 * L + 0.14 + 0.05 * L));
  CHECK(2 * plain->links[5].halfExtents.x == Approx(0.07 * L + 0.15 * L + 0.05 * L));
  // Forward is +Z: the Bullet X axis of the foot (its length) points there.
  CHECK(glm::length(plain->links[8].jointToBody * Vec3(1, 0, 0) - Vec3(0, 0, 1)) < 1e-9);
}

TEST_CASE("Physics body model: an implausible body scale is an error", "[physics][errors]") {
  auto tiny = fitBodyModel(someJoints(), bendingKnees(), 0.001, PhysicsSettings{}, NoChildren{});
  REQUIRE_FALSE(tiny.ok());
  CHECK(tiny.error().code == ErrorCode::kValidationError);
  CHECK_THAT(tiny.error().message, Catch::Contains("implausible body scale"));
}

TEST_CASE("Physics body model: link targets of the reference's frames give its joint angles and planted feet", "[physics]") {
  const std::vector<RoleFrames> fr = bendingKnees();
  auto fit = fitBodyModel(someJoints(), fr, kReferenceBodyScale, PhysicsSettings{}, NoChildren{});
  REQUIRE(fit.ok());
  LinkTargets t;
  linkTargetsFromFrames(*fit, fr[1], t);
  CHECK(t.hingeAngle[4] == Approx(0.5));
  CHECK(t.hingeAngle[10] == Approx(0.5));
  CHECK(t.hingeAngle[3] == 0.0);  // not a hinge
  CHECK(physics::detail::rotationAngle(t.relative[4], axisAngle(Vec3(1, 0, 0), 0.5)) < 1e-9);
  // Knees bent half a radian lift the ankles 5 cm: not planted (within 0.04 L of their lowest).
  CHECK_FALSE(t.footPlanted[0]);
  CHECK_FALSE(t.footPlanted[1]);
  // Frame 0 has them at their lowest: planted; the root COM is the middle of the pelvis capsule,
  // halfway between the pelvis joint and the hips' midpoint.
  linkTargetsFromFrames(*fit, fr[0], t);
  CHECK(t.footPlanted[0]);
  CHECK(t.footPlanted[1]);
  CHECK(glm::length(t.rootCom - Vec3(0, 0.975, 0)) < 1e-12);
  CHECK(glm::length(t.ankle[1] - Vec3(-0.1, 0.13, 0)) < 1e-12);
  // The same pose 0.1 m up: neither foot is planted.
  linkTargetsFromFrames(*fit, bendingKnees(0.1)[0], t);
  CHECK_FALSE(t.footPlanted[0]);
  // Hinge angles beyond the limits are clamped into them.
  std::array<Quat, kLinkCount> local;
  local.fill(Quat(1, 0, 0, 0));
  local[4] = axisAngle(Vec3(1, 0, 0), -1.0);
  linkTargetsFromFrames(*fit, framesWith(local), t);
  CHECK(t.hingeAngle[4] == Approx(fit->links[4].hingeLo));
}
