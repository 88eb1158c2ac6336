// The edit's IK (body_ik_solver.hpp): targets met where reachable, feet kept, hands held out of the
// body, continuity between frames, and the same answer on a rig with other conventions.
#include <cmath>
#include <vector>

#include <array>

#include <catch2/catch.hpp>

#include <eemc/edit/heuristic_rules.hpp>
#include <eemc/ik/body_ik_solver.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/no_allocation_scope.hpp"
#include "support/test_rigs.hpp"

using namespace eemc;

namespace {

template <class S>
struct Kin {
  std::vector<Vec3> wp;
  std::vector<Quat> wr;
  PerRole<Vec3> roles{};
  HeadingFrame heading;
  Kin(const S& s, const Pose& p) : wp(static_cast<std::size_t>(SkeletonTraits<S>::jointCount(s))), wr(wp.size()) {
    forwardKinematics(s, p, wp, wr);
    canonicalRolePositions(s, wp, roles);
    heading = headingFrameOf(roles);
  }
  const Vec3& operator[](Role r) const { return roles[index(r)]; }
};

// Targets where a pose puts the effectors (elbows as poles): reachable by construction.
BodyIkTargets targetsAt(const Kin<Skeleton>& g) {
  BodyIkTargets t;
  t.pelvis = g[Role::kPelvis];
  t.neck = g[Role::kNeck];
  t.wrist = {g[Role::kLeftWrist], g[Role::kRightWrist]};
  t.elbow = {g[Role::kLeftElbow], g[Role::kRightElbow]};
  t.ankle = {g[Role::kLeftAnkle], g[Role::kRightAnkle]};
  return t;
}

BodyIkTargets ruleTargets(const Kin<Skeleton>& base, const RuleCoefficients& c, const Pad& pad, double s) {
  PerRole<Vec3> local{};
  for (std::size_t r = 0; r < kRoleCount; ++r) local[r] = base.heading.toLocal(base.roles[r]);
  const RuleTargets rt = applyHeuristicRules(local, c, pad, s);
  const HeadingFrame& h = base.heading;
  BodyIkTargets t;
  t.pelvis = h.toWorld(rt.pelvis);
  t.neck = h.toWorld(rt.neck);
  for (int side = 0; side < 2; ++side) {
    t.wrist[side] = h.toWorld(rt.wrist[side]);
    t.elbow[side] = h.toWorld(rt.elbow[side]);
    t.ankle[side] = h.toWorld(rt.ankle[side]);
  }
  t.neckPitch = rt.neckPitch;
  t.neckPitchWeight = 1.0;
  return t;
}

// The sample walk with a solver and its context ready: where most cases start.
struct SampleWalkSolve {
  SampleWalkSolve() { ctx.prepare(solver); }
  const BvhClip clip = makeSampleWalk();
  const Skeleton& s = clip.skeleton;
  BodyIkSolver<Skeleton> solver = BodyIkSolver<Skeleton>::create(s).value();
  BodyIkContext ctx;
};

double angleBetween(const Quat& a, const Quat& b) { return 2.0 * std::acos(std::min(1.0, std::abs(glm::dot(a, b)))); }

}  // namespace

TEST_CASE_METHOD(SampleWalkSolve, "Body IK: targets where the input has them change nothing", "[ik][body]") {
  for (int f : {0, 13, 40, 77}) {
    const Pose base = clip.pose(f);
    const Kin<Skeleton> k(s, base);
    Pose out = base;
    const BodyIkReport r = solver.solve(out.translations, out.rotations, targetsAt(k), k.heading, f == 0 ? 0.0 : clip.frameTime, ctx);
    INFO("frame " << f);
    CHECK(r.unreachable == 0);
    CHECK(r.maxError < 1e-9);
    CHECK(r.keptOut == 0);
    CHECK(r.rateLimited == 0);
    for (int j = 0; j < s.jointCount(); ++j) CHECK(angleBetween(out.rotations[j], base.rotations[j]) < 1e-7);
    CHECK(glm::length(out.translations[0] - base.translations[0]) < 1e-12);
  }
}

TEST_CASE_METHOD(SampleWalkSolve, "Body IK: reachable targets of a known pose are met to a millimetre; feet keep their orientation", "[ik][body]") {
  const Pose base = clip.pose(20);
  // The goal: the pelvis 4 cm lower, the chest bent, an arm raised, an elbow and a knee flexed.
  Pose goal = base;
  auto turn = [&](const char* joint, Vec3 axis, double deg) {
    const int j = s.findJoint(joint);
    goal.rotations[j] = axisAngle(glm::normalize(axis), degToRad(deg)) * goal.rotations[j];
  };
  goal.translations[s.findJoint("Hips")].y -= 0.04;
  turn("Chest", {1, 0, 0}, 12);
  turn("UpperArm_L", {0, 0, 1}, 25);
  turn("LowerArm_R", {1, 0, 0}, -20);
  turn("LowerLeg_L", {1, 0, 0}, 15);
  const Kin<Skeleton> g(s, goal), k(s, base);
  Pose out = base;
  const BodyIkReport r = solver.solve(out.translations, out.rotations, targetsAt(g), k.heading, 0.0, ctx);
  const Kin<Skeleton> o(s, out);
  INFO("unreachable " << r.unreachable << ", max error " << r.maxError << " m, spine iterations " << r.spineIterations);
  CHECK(r.unreachable == 0);
  CHECK(r.maxError < 1e-3);
  CHECK(r.hingeViolations == 0);
  for (Role role : {Role::kPelvis, Role::kNeck, Role::kLeftWrist, Role::kRightWrist, Role::kLeftAnkle, Role::kRightAnkle})
    CHECK(glm::length(o[role] - g[role]) < 1e-3);
  // Feet: the same world orientation as the input's (the ankle joints' world rotations).
  for (const char* foot : {"Foot_L", "Foot_R"}) {
    const auto j = static_cast<std::size_t>(s.findJoint(foot));
    CHECK(angleBetween(o.wr[j], k.wr[j]) < 1e-9);
  }
  // The root path is the game's: the pelvis (this rig's root) only moved down, not across.
  CHECK(out.translations[0].x == base.translations[0].x);
  CHECK(out.translations[0].z == base.translations[0].z);
  CHECK(out.rotations[0] == base.rotations[0]);
}

TEST_CASE_METHOD(SampleWalkSolve, "Body IK: the pelvis is never raised beyond the legs' reach and drops for a longer stride", "[ik][body]") {
  const Pose base = clip.pose(33);
  const Kin<Skeleton> k(s, base);
  BodyIkTargets t = targetsAt(k);
  t.pelvis.y += 0.2;  // far above what the legs reach
  Pose out = base;
  BodyIkReport r = solver.solve(out.translations, out.rotations, t, k.heading, 0.0, ctx);
  Kin<Skeleton> o(s, out);
  CHECK(r.unreachable >= 1);
  CHECK(o[Role::kPelvis].y < k[Role::kPelvis].y + 0.05);
  for (Role a : {Role::kLeftAnkle, Role::kRightAnkle}) CHECK(glm::length(o[a] - k[a]) < 1e-3);  // feet stay planted
  // An ankle target beyond the leg's reach from where the hip is: the pelvis comes down so it reaches.
  t = targetsAt(k);
  const double leg = glm::length(k[Role::kLeftKnee] - k[Role::kLeftHip]) + glm::length(k[Role::kLeftAnkle] - k[Role::kLeftKnee]);
  const Vec3 hip = k[Role::kLeftHip];
  t.ankle[0] = Vec3(hip.x, k[Role::kLeftAnkle].y, hip.z) + 0.6 * leg * k.heading.forward;
  REQUIRE(glm::length(t.ankle[0] - hip) > leg);
  out = base;
  ctx.reset();
  r = solver.solve(out.translations, out.rotations, t, k.heading, 0.0, ctx);
  o = Kin<Skeleton>(s, out);
  CHECK(o[Role::kPelvis].y < k[Role::kPelvis].y - 1e-3);
  CHECK(glm::length(o[Role::kLeftAnkle] - t.ankle[0]) < 1e-3);
  CHECK(glm::length(o[Role::kRightAnkle] - t.ankle[1]) < 1e-3);
}

TEST_CASE_METHOD(SampleWalkSolve, "Body IK: a raise the legs cannot follow carries the upper body's targets down with the pelvis", "[ik][body]") {
  // The expression layer raises the whole body (pelvis, neck, elbows and wrists alike) for a style
  // that walks taller; where the legs cannot follow, the arms must keep their shape, not reach up.
  const Pose base = clip.pose(33);
  const Kin<Skeleton> k(s, base);
  BodyIkTargets t = targetsAt(k);
  const Vec3 up(0.0, 0.05, 0.0);
  t.pelvis += up, t.neck += up;
  for (std::size_t side = 0; side < 2; ++side) t.wrist[side] += up, t.elbow[side] += up;
  Pose out = base;
  solver.solve(out.translations, out.rotations, t, k.heading, 0.0, ctx);
  const Kin<Skeleton> o(s, out);
  const double drop = k[Role::kPelvis].y + up.y - o[Role::kPelvis].y;
  REQUIRE(drop > 0.01);  // the legs could not follow the whole raise
  auto flexion = [](const Kin<Skeleton>& g, Role a, Role b, Role c) { return degreesBetween(g[a] - g[b], g[c] - g[b]); };
  for (auto [shoulder, elbow, wrist] : {std::array{Role::kLeftShoulder, Role::kLeftElbow, Role::kLeftWrist},
                                        std::array{Role::kRightShoulder, Role::kRightElbow, Role::kRightWrist}}) {
    CHECK(flexion(o, shoulder, elbow, wrist) == Approx(flexion(k, shoulder, elbow, wrist)).margin(0.5));
    // Each wrist is where its target is once the pelvis' drop is taken off.
    CHECK(glm::length(o[wrist] - (k[wrist] + up - Vec3(0.0, drop, 0.0))) < 2e-3);
  }
  CHECK(glm::length((o[Role::kNeck] - o[Role::kPelvis]) - (k[Role::kNeck] - k[Role::kPelvis])) < 2e-3);  // the spine as it was
}

TEST_CASE_METHOD(SampleWalkSolve, "Body IK: neck pitch is absolute, positive looks up, and blends by its weight", "[ik][body]") {
  const Pose base = clip.pose(10);
  const Kin<Skeleton> k(s, base);
  const auto head = static_cast<std::size_t>(s.findJoint("Head")), neck = static_cast<std::size_t>(s.findJoint("Neck"));
  auto headLean = [&](double pitch, double weight) {
    BodyIkTargets t = targetsAt(k);
    t.neckPitch = pitch;
    t.neckPitchWeight = weight;
    Pose p = base;
    ctx.reset();
    solver.solve(p.translations, p.rotations, t, k.heading, 0.0, ctx);
    const Kin<Skeleton> o(s, p);
    const Vec3 d = k.heading.toLocal(o.wp[head]) - k.heading.toLocal(o.wp[neck]);
    return std::atan2(d.z, d.y);  // lean of the head forward from vertical
  };
  const double up = headLean(0.2, 1.0), level = headLean(0.0, 1.0), down = headLean(-0.4, 1.0);
  CHECK(up < level);
  CHECK(level < down);
  CHECK(level - up == Approx(0.2).margin(0.02));
  CHECK(down - level == Approx(0.4).margin(0.04));
  const double own = headLean(0.0, 0.0), halfway = headLean(-0.4, 0.5);
  CHECK(halfway == Approx(0.5 * (own + down)).margin(0.02));
}

TEST_CASE_METHOD(SampleWalkSolve, "Body IK: a wrist target inside the thighs or the torso is held out; never deeper than the input",
                 "[ik][body][keepout]") {
  const Pose base = clip.pose(40);
  const Kin<Skeleton> k(s, base);
  BodyIkTargets t = targetsAt(k);
  // The left wrist asked into the middle of the hips, the right one into the chest.
  t.wrist[0] = 0.5 * (k[Role::kLeftHip] + k[Role::kRightHip]) + Vec3(0.0, -0.1, 0.0);
  t.wrist[1] = 0.5 * (k[Role::kPelvis] + k[Role::kNeck]);
  Pose out = base;
  const BodyIkReport r = solver.solve(out.translations, out.rotations, t, k.heading, 0.0, ctx);
  const Kin<Skeleton> o(s, out);
  CHECK(r.keptOut == 2);
  const double L = solver.bodyScale();
  const auto [torso, thighs] =
      bodyKeepOutVolumes(o[Role::kPelvis], o[Role::kNeck], o[Role::kLeftHip], o[Role::kRightHip], o[Role::kLeftKnee], o[Role::kRightKnee], L);
  for (Role w : {Role::kLeftWrist, Role::kRightWrist}) {
    CHECK(distanceToCore(o[w], torso) >= torso.radius - 1e-3);
    CHECK(distanceToCore(o[w], thighs) >= thighs.radius - 1e-3);
  }
  // Turned off, the same targets are met.
  BodyIkSettings off;
  off.torsoKeepOut = off.thighKeepOut = 0.0;
  auto free = BodyIkSolver<Skeleton>::create(s, off).value();
  Pose freeOut = base;
  ctx.reset();
  CHECK(free.solve(freeOut.translations, freeOut.rotations, t, k.heading, 0.0, ctx).keptOut == 0);
}

TEST_CASE_METHOD(SampleWalkSolve, "Body IK: a target that jumps between frames turns joints no faster than the input plus the margin", "[ik][body]") {
  Pose previousIn = clip.pose(0), previousOut = previousIn;
  {
    const Kin<Skeleton> k(s, previousIn);
    solver.solve(previousOut.translations, previousOut.rotations, targetsAt(k), k.heading, 0.0, ctx);
  }
  const double margin = solver.settings().maxExtraTurnSpeed * clip.frameTime;
  int limited = 0;
  for (int f = 1; f < 30; ++f) {
    const Pose in = clip.pose(f);
    const Kin<Skeleton> k(s, in);
    BodyIkTargets t = targetsAt(k);
    if (f == 10) t.wrist[0] += Vec3(0.0, 0.25, 0.2);  // one frame asks for the hand 30 cm away
    Pose out = in;
    limited += solver.solve(out.translations, out.rotations, t, k.heading, clip.frameTime, ctx).rateLimited;
    for (int j = 0; j < s.jointCount(); ++j)
      CHECK(angleBetween(previousOut.rotations[j], out.rotations[j]) <= angleBetween(previousIn.rotations[j], in.rotations[j]) + margin + 1e-9);
    previousIn = in;
    previousOut = out;
  }
  CHECK(limited > 0);
}

TEST_CASE("Body IK: the same edit on a rig with turned bind frames, CMU names, Z up and inches", "[ik][body][rigs]") {
  const BvhClip clip = makeSampleWalk();
  const Skeleton& s = clip.skeleton;
  const test::RigConversion c = test::convertRig(s, Axis::kZ, 0.0254, 11);
  REQUIRE(validateRoles(c.rig).ok());
  auto a = BodyIkSolver<Skeleton>::create(s).value();
  auto b = BodyIkSolver<test::TestRig>::create(c.rig).value();
  CHECK(b.bodyScale() == Approx(a.bodyScale()).epsilon(1e-12));
  BodyIkContext ca, cb;
  ca.prepare(a);
  cb.prepare(b);
  double worst = 0.0;
  for (int f = 0; f < 60; ++f) {
    const Pose in = clip.pose(f);
    const Kin<Skeleton> k(s, in);
    BodyIkTargets t = ruleTargets(k, {0.7, 1.3, 0.6, 0.6, 1.3, 0.7, 0.5}, Pad{-0.6f, -0.4f, -0.3f}, a.bodyFactor());
    // The neck pitch is measured from each rig's own rest pose (its restRotation), so it agrees too.
    REQUIRE(t.neckPitchWeight > 0.0);
    Pose outA = in, outB = test::toRig(c, in);
    const double dt = f == 0 ? 0.0 : clip.frameTime;
    const BodyIkReport ra = a.solve(outA.translations, outA.rotations, t, k.heading, dt, ca);
    const BodyIkReport rb = b.solve(outB.translations, outB.rotations, t, k.heading, dt, cb);
    CHECK(ra.keptOut == rb.keptOut);
    const Kin<Skeleton> ka(s, outA), kb(s, test::fromRig(c, outB));
    for (std::size_t j = 0; j < ka.wp.size(); ++j) worst = std::max(worst, glm::length(ka.wp[j] - kb.wp[j]));
  }
  INFO("largest joint difference " << worst << " m");
  CHECK(worst < 1e-6);
}

TEST_CASE("Body IK: longer spines and legs that hang from the spine solve too", "[ik][body]") {
  const BvhClip clip = makeSampleWalk();
  const Skeleton& s = clip.skeleton;
  // Three more joints between the chest and the neck.
  std::vector<JointDesc> joints;
  const int neck = s.roleJoint(Role::kNeck), chest = s.joint(neck).parent;
  std::vector<int> renamed(static_cast<std::size_t>(s.jointCount()));
  for (int j = 0; j < s.jointCount(); ++j) {
    JointDesc d = s.joint(j);
    if (d.parent >= 0) d.parent = renamed[static_cast<std::size_t>(d.parent)];
    if (j == neck) {
      d.parent = static_cast<int>(joints.size()) - 1;
      d.restOffset /= 4.0;
    }
    renamed[static_cast<std::size_t>(j)] = static_cast<int>(joints.size());
    joints.push_back(d);
    if (j == chest)
      for (int e = 0; e < 3; ++e) {
        JointDesc x;
        x.name = "SpineExtra" + std::to_string(e);
        x.parent = static_cast<int>(joints.size()) - 1;
        x.restOffset = s.joint(neck).restOffset / 4.0;
        joints.push_back(x);
      }
  }
  const Skeleton longer = Skeleton::create(joints, s.canonicalFrame()).value();
  auto solver = BodyIkSolver<Skeleton>::create(longer).value();
  CHECK(solver.spine().chain().size() == 5);
  Pose base(longer.jointCount());
  for (int j = 0; j < longer.jointCount(); ++j) base.translations[j] = longer.restOffset(j);
  const Pose original = clip.pose(20);
  for (int j = 0; j < s.jointCount(); ++j) {
    base.rotations[renamed[static_cast<std::size_t>(j)]] = original.rotations[j];
    if (j == 0) base.translations[0] = original.translations[0];
  }
  const Kin<Skeleton> k(longer, base);
  BodyIkTargets t = targetsAt(k);
  t.neck += 0.04 * k.heading.forward - Vec3(0.0, 0.02, 0.0);
  BodyIkContext ctx;
  ctx.prepare(solver);
  Pose out = base;
  const BodyIkReport r = solver.solve(out.translations, out.rotations, t, k.heading, 0.0, ctx);
  CHECK(r.spineConverged);
  CHECK(r.unreachable == 0);
  CHECK(glm::length(Kin<Skeleton>(longer, out)[Role::kNeck] - t.neck) < 1e-3);

  // Hips parented to the spine: the spine then moves the legs, which re-solve to hold the feet.
  std::vector<JointDesc> coupledJoints;
  for (int j = 0; j < s.jointCount(); ++j) coupledJoints.push_back(s.joint(j));
  const int spine = s.findJoint("Spine");
  Pose coupledBase = clip.pose(20);
  for (const char* name : {"UpperLeg_L", "UpperLeg_R"}) {
    const int hip = s.findJoint(name);
    coupledJoints[static_cast<std::size_t>(hip)].parent = spine;
    coupledJoints[static_cast<std::size_t>(hip)].restOffset -= coupledJoints[static_cast<std::size_t>(spine)].restOffset;
    coupledBase.translations[hip] -= coupledBase.translations[spine];
  }
  const Skeleton coupled = Skeleton::create(coupledJoints, s.canonicalFrame()).value();
  auto coupledSolver = BodyIkSolver<Skeleton>::create(coupled).value();
  const Kin<Skeleton> kc(coupled, coupledBase);
  BodyIkTargets tc = targetsAt(kc);
  tc.neck += 0.05 * kc.heading.forward - Vec3(0.0, 0.03, 0.0);  // forward and down: within the spine's reach
  BodyIkContext cc;
  cc.prepare(coupledSolver);
  Pose coupledOut = coupledBase;
  const BodyIkReport rc = coupledSolver.solve(coupledOut.translations, coupledOut.rotations, tc, kc.heading, 0.0, cc);
  const Kin<Skeleton> oc(coupled, coupledOut);
  CHECK(glm::length(oc[Role::kNeck] - tc.neck) < 1e-3);
  // The bend carries the hips along; a foot the leg can still reach is held, one it cannot is reported.
  for (Role ankle : {Role::kLeftAnkle, Role::kRightAnkle}) {
    const double miss = glm::length(oc[ankle] - kc[ankle]);
    if (miss > 1e-3) {
      CHECK(rc.unreachable > 0);
      CHECK(rc.maxShortfall >= miss - 1e-3);
    }
  }
}

TEST_CASE_METHOD(SampleWalkSolve, "Body IK: a solve allocates nothing; bad settings are errors naming the field", "[ik][body][alloc][errors]") {
  const Pose base = clip.pose(50);
  const Kin<Skeleton> k(s, base);
  const BodyIkTargets t = ruleTargets(k, {0.8, 1.3, 1.2, 0.7, 1.1, 1.3, 0.6}, Pad{-0.6f, -0.4f, -0.3f}, solver.bodyFactor());
  Pose out = base;
  {
    eemc_test::NoAllocationScope scope;
    solver.solve(out.translations, out.rotations, t, k.heading, 0.0, ctx);
    out = base;
    solver.solve(out.translations, out.rotations, t, k.heading, clip.frameTime, ctx);
    CHECK(scope.allocations() == 0);
  }
  auto expectError = [&](BodyIkSettings settings, const char* field) {
    auto r = BodyIkSolver<Skeleton>::create(s, settings);
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains(field));
  };
  BodyIkSettings b;
  b = {};
  b.arms.softReach = -0.1;
  expectError(b, "arms.softReach");
  b = {};
  b.legs.maxFlexion = 4.0;
  expectError(b, "legs.maxFlexion");
  b = {};
  b.torsoKeepOut = 2.0;
  expectError(b, "torsoKeepOut");
  b = {};
  b.thighKeepOut = std::nan("");
  expectError(b, "thighKeepOut");
  b = {};
  b.maxExtraTurnSpeed = std::numeric_limits<double>::infinity();
  expectError(b, "maxExtraTurnSpeed");
  b = {};
  b.spine.reach = 0.0;
  expectError(b, "reach");
  JointDesc lone;
  lone.name = "Hips";
  CHECK_THAT(BodyIkSolver<Skeleton>::create(Skeleton::create({lone}).value()).error().message, Catch::Contains("roles not found"));
}

TEST_CASE("Body IK: a rig's rest rotations must be unit quaternions", "[ik][body][rigs][errors]") {
  const BvhClip clip = makeSampleWalk();
  test::RigConversion c = test::convertRig(clip.skeleton, Axis::kY, 1.0, 3);
  REQUIRE(BodyIkSolver<test::TestRig>::create(c.rig).ok());
  const int neck = c.rig.roleJoint(Role::kNeck);
  c.rig.rests[static_cast<std::size_t>(neck)] = Quat(2, 0, 0, 0);
  const auto bad = BodyIkSolver<test::TestRig>::create(c.rig);
  REQUIRE_FALSE(bad.ok());
  CHECK_THAT(bad.error().message, Catch::Contains("joint " + std::to_string(neck)) && Catch::Contains("rest rotation"));
  c.rig.rests[static_cast<std::size_t>(neck)] = Quat(std::nan(""), 0, 0, 0);
  CHECK_FALSE(BodyIkSolver<test::TestRig>::create(c.rig).ok());
}
