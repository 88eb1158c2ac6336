#include <cmath>
#include <limits>
#include <vector>

#include <random>

#include <Eigen/Cholesky>
#include <catch2/catch.hpp>

#include <eemc/heuristic_rules.hpp>
#include <eemc/full_body_ik_solver.hpp>
#include <eemc/sample_motion.hpp>

using namespace eemc;

namespace {

struct Frame {
  Pose pose;
  std::vector<Vec3> wp;
  std::vector<Quat> wr;
  PerRole<Vec3> world{};  // canonical
  PerRole<Vec3> local{};  // heading frame
  HeadingFrame heading;
};

Frame frameOf(const Skeleton& s, const Pose& pose) {
  Frame f;
  f.pose = pose;
  f.wp.resize(s.jointCount());
  f.wr.resize(s.jointCount());
  forwardKinematics(s, pose, f.wp, f.wr);
  canonicalRolePositions(s, f.wp, f.world);
  f.heading = headingFrameOf(f.world);
  for (std::size_t r = 0; r < kRoleCount; ++r) f.local[r] = f.heading.toLocal(f.world[r]);
  return f;
}

FullBodyIkTargets targetsFrom(const RuleTargets& t, const HeadingFrame& h) {
  FullBodyIkTargets ik;
  ik.pelvis = h.toWorld(t.pelvis);
  ik.positions = {h.toWorld(t.neck),     h.toWorld(t.wrist[0]), h.toWorld(t.wrist[1]), h.toWorld(t.elbow[0]),
                  h.toWorld(t.elbow[1]), h.toWorld(t.ankle[0]), h.toWorld(t.ankle[1])};
  return ik;
}

// Targets where a goal pose puts the effectors: reachable by construction.
FullBodyIkTargets targetsAt(const Frame& g) {
  FullBodyIkTargets ik;
  ik.pelvis = g.world[index(Role::kPelvis)];
  ik.positions = {g.world[index(Role::kNeck)],      g.world[index(Role::kLeftWrist)], g.world[index(Role::kRightWrist)],
                  g.world[index(Role::kLeftElbow)], g.world[index(Role::kRightElbow)], g.world[index(Role::kLeftAnkle)],
                  g.world[index(Role::kRightAnkle)]};
  return ik;
}

double maxJointMove(const Frame& a, const Frame& b) {
  double m = 0.0;
  for (std::size_t j = 0; j < a.wp.size(); ++j) m = std::max(m, glm::length(a.wp[j] - b.wp[j]));
  return m;
}

}  // namespace

TEST_CASE("Rules: each rule moves what SPEC §7 says by the stated amount", "[rules]") {
  const double s = 0.9;
  SECTION("g1 pelvis height") {
    CHECK(rules::pelvisHeight({0, 0, 0}, 1.5, s).y == Approx(0.08 * s * 0.5));
    CHECK(rules::pelvisHeight({0.1, 0.2, 0.3}, 1.0, s) == Vec3(0.1, 0.2, 0.3));
  }
  SECTION("g2 neck base: both branches, continuous through delta = 0") {
    const Vec3 neck(0, 0.5, 0.05);
    const Vec3 a = rules::neckBase(neck, 1.2, Pad{-0.5f, 0.8f, 0.9f}, s);  // P < 0, D > 0
    CHECK(a.z == Approx(0.05 + 0.12 * s * 0.2));
    CHECK(a.y == Approx(0.5 - 0.12 * s * 0.2));
    const Vec3 b = rules::neckBase(neck, 1.2, Pad{0.8f, 0.5f, 0.15f}, s);  // delta > 0: k = 0.025
    CHECK(b.z == Approx(0.05 - 0.025 * s * 0.2));
    const Vec3 c = rules::neckBase(neck, 0.8, Pad{-0.6f, 0.7f, -0.8f}, s);  // A > 0, D < 0: k = 0.25
    CHECK(c.y == Approx(0.5 + 0.25 * s * -0.2));
    const Vec3 d = rules::neckBase(neck, 0.8, Pad{-0.6f, -0.4f, -0.3f}, s);  // otherwise k = 0.1
    CHECK(d.z == Approx(0.05 + 0.1 * s * 0.2));
    for (Pad pad : {Pad{-0.5f, 0.8f, 0.9f}, Pad{0.8f, 0.5f, 0.15f}, Pad{-0.6f, 0.7f, -0.8f}}) {
      CHECK(glm::length(rules::neckBase(neck, 1.0 + 1e-9, pad, s) - neck) < 1e-9);
      CHECK(glm::length(rules::neckBase(neck, 1.0 - 1e-9, pad, s) - neck) < 1e-9);
    }
  }
  SECTION("g3 wrists") {
    const Vec3 pelvis(0, 0, 0), wrist(-0.2, -0.1, 0.0), neck(0, 0.5, 0);
    const Vec3 w1 = rules::wristFromHips(wrist, pelvis, 1.4, s);
    CHECK(glm::length(w1 - wrist) == Approx(0.5 * s * 0.4));
    CHECK(glm::dot(glm::normalize(w1 - wrist), glm::normalize(wrist - pelvis)) == Approx(1.0));
    const Vec3 h = neck + Vec3(0, 0, 0.4 * s);
    const Vec3 v = glm::normalize(h - w1);
    const Vec3 toward = rules::wristToChest(w1, neck, 0.6, Pad{0.8f, 0.5f, 0.15f}, s);  // w1 - 0.5 s (c-1) v: toward h
    CHECK(glm::length(toward - (w1 + 0.5 * s * 0.4 * v)) < 1e-12);
    const Vec3 sad = rules::wristToChest(w1, neck, 1.2, Pad{-0.6f, -0.4f, -0.3f}, s);  // A < 0 and D < 0
    CHECK(glm::length(sad - (w1 + 0.5 * s * 0.2 * Vec3(-v.x, v.y, -v.z))) < 1e-12);
  }
  SECTION("g4 elbows keep clear of the mid-plane on their own side") {
    const Vec3 pelvis(0, 0, 0);
    const Vec3 e = rules::elbow({-0.05, 0.2, 0.0}, pelvis, 1.0, s, true);
    CHECK(e.x == Approx(-0.15 * s));
    const Vec3 r = rules::elbow({0.05, 0.2, 0.0}, pelvis, 1.0, s, false);
    CHECK(r.x == Approx(0.15 * s));
    const Vec3 out = rules::elbow({-0.3, 0.2, 0.0}, pelvis, 1.2, s, true);
    CHECK(glm::length(out - Vec3(-0.3, 0.2, 0.0)) == Approx(0.5 * s * 0.2));
  }
  SECTION("g5 feet: clamped, horizontal, symmetric") {
    Vec3 l(-0.1, 0.05, 0.3), r(0.1, 0.08, -0.3);
    rules::feet(l, r, 3.0, s);  // clamps to 1.5
    const Vec3 dir = glm::normalize(Vec3(-0.2, 0, 0.6));
    CHECK(glm::length(l - (Vec3(-0.1, 0.05, 0.3) + 0.2 * s * 0.5 * dir)) < 1e-12);
    CHECK(glm::length(r - (Vec3(0.1, 0.08, -0.3) - 0.2 * s * 0.5 * dir)) < 1e-12);
    CHECK(l.y == 0.05);
  }
  SECTION("g6 neck pitch") {
    CHECK(rules::neckPitch(1.0, Pad{0.2f, 0.0f, 0.0f}) == Approx(0.1));
    CHECK(rules::neckPitch(0.0, Pad{-1.0f, -0.5f, 0.0f}) == Approx(-kPi / 3));
    CHECK(rules::neckPitch(2.0, Pad{1.0f, 0.0f, 0.0f}) == Approx(kPi / 12));
    CHECK(rules::neckPitch(0.5, Pad{-0.5f, 0.8f, 0.9f}) == Approx(-0.1));  // aroused: at least -0.1
  }
}

TEST_CASE("Rules + IK: neutral coefficients leave the pose where it was", "[rules][ik]") {
  const BvhClip clip = makeSampleWalk();
  const Skeleton& s = clip.skeleton;
  auto solver = FullBodyIkSolver<Skeleton>::create(s);
  REQUIRE(solver.ok());
  FullBodyIkWorkspace ws;
  ws.prepare(*solver);
  for (int f : {0, 13, 40, 77}) {
    const Frame base = frameOf(s, clip.pose(f));
    const RuleTargets t = applyHeuristicRules(base.local, kNeutralCoefficients, Pad{0.3f, -0.2f, 0.1f}, solver->bodyFactor());
    Pose out = base.pose;
    const FullBodyIkReport rep = solver->solve(s, out.translations, out.rotations, targetsFrom(t, base.heading), base.heading, ws);
    INFO("frame " << f);
    // Elbows already clear of the mid-plane, so every target is the current position.
    CHECK(rep.converged);
    CHECK(rep.iterations == 0);
    CHECK(maxJointMove(base, frameOf(s, out)) < 1e-9);
  }
}

TEST_CASE("IK: reaches targets made by a known pose, respects hinges, keeps the root", "[ik]") {
  const BvhClip clip = makeSampleWalk();
  const Skeleton& s = clip.skeleton;
  auto solver = FullBodyIkSolver<Skeleton>::create(s);
  REQUIRE(solver.ok());
  CHECK(solver->dofCount() == 2 * 3 + 4 * (3 + 1));  // Spine, Chest; shoulders/hips 3, elbows/knees 1
  FullBodyIkWorkspace ws;
  ws.prepare(*solver);
  const Frame base = frameOf(s, clip.pose(20));
  // A reachable goal: bend the chest, raise an arm, flex an elbow and a knee.
  Pose goal = base.pose;
  auto turn = [&](const char* joint, Vec3 axis, double deg) {
    const int j = s.findJoint(joint);
    goal.rotations[j] = axisAngle(glm::normalize(axis), degToRad(deg)) * goal.rotations[j];
  };
  turn("Chest", {1, 0, 0}, 12);
  turn("UpperArm_L", {0, 0, 1}, 25);
  turn("LowerArm_R", {1, 0, 0}, -20);
  turn("LowerLeg_L", {1, 0, 0}, 15);
  const Frame g = frameOf(s, goal);
  const FullBodyIkTargets targets = targetsAt(g);
  double before = 0.0;
  for (int t = 0; t < kFullBodyIkTargetCount; ++t) {
    static const Role roles[] = {Role::kNeck, Role::kLeftWrist, Role::kRightWrist, Role::kLeftElbow, Role::kRightElbow, Role::kLeftAnkle, Role::kRightAnkle};
    before = std::max(before, glm::length(targets.positions[t] - base.world[index(roles[t])]));
  }
  Pose out = base.pose;
  const FullBodyIkReport rep = solver->solve(s, out.translations, out.rotations, targets, base.heading, ws);
  INFO("initial error " << before << " m, final " << rep.maxError << " m after " << rep.iterations << " iterations");
  CHECK(before > 0.05);
  // SPEC §8's damping (0.1) and 20-iteration cap trade accuracy for smoothness: within the cap the
  // error falls by more than 95 %. With light damping the same Jacobian converges to tolerance in a
  // few Gauss-Newton steps, which a wrong Jacobian column would not.
  CHECK(rep.maxError < 0.05 * before);
  CHECK(rep.hingeViolations == 0);
  FullBodyIkSettings light;
  light.damping = 1e-6;
  auto slow = FullBodyIkSolver<Skeleton>::create(s, light);
  REQUIRE(slow.ok());
  Pose outSlow = base.pose;
  const FullBodyIkReport repSlow = slow->solve(s, outSlow.translations, outSlow.rotations, targets, base.heading, ws);
  INFO("light damping: " << repSlow.maxError << " m after " << repSlow.iterations);
  CHECK(repSlow.converged);
  CHECK(repSlow.iterations <= 10);
  CHECK(repSlow.maxError <= 1e-4 * slow->bodyFactor());
  const Frame solved = frameOf(s, out);
  CHECK(glm::length(solved.world[index(Role::kPelvis)] - base.world[index(Role::kPelvis)]) < 1e-12);

  // Unreachable: ankle far below the leg. The knee must not hyperextend past straight.
  FullBodyIkTargets far = targets;
  far.positions[5] = base.world[index(Role::kLeftAnkle)] + Vec3(0, -0.5, 0);
  Pose out2 = base.pose;
  const FullBodyIkReport rep2 = solver->solve(s, out2.translations, out2.rotations, far, base.heading, ws);
  CHECK_FALSE(rep2.converged);
  CHECK((rep2.iterations == solver->settings().maxIterations || rep2.stalled));
  CHECK(rep2.hingeViolations == 0);
}

// The sample walk with `extra` more spine joints between the chest and the neck (the neck's offset
// split evenly along them), so the upper body's J'J block grows by 3 columns per joint.
Skeleton withLongerSpine(const Skeleton& s, int extra) {
  const int neck = SkeletonTraits<Skeleton>::roleJoint(s, Role::kNeck);
  const int chest = s.joint(neck).parent;
  std::vector<JointDesc> joints;
  std::vector<int> renamed(s.jointCount());
  for (int j = 0; j < s.jointCount(); ++j) {
    JointDesc d = s.joint(j);
    if (d.parent >= 0) d.parent = renamed[d.parent];
    if (j == neck) {
      d.parent = static_cast<int>(joints.size()) - 1;
      d.restOffset /= double(extra + 1);
    }
    renamed[j] = static_cast<int>(joints.size());
    joints.push_back(d);
    if (j == chest)
      for (int e = 0; e < extra; ++e) {
        JointDesc x;
        x.name = "SpineExtra" + std::to_string(e);
        x.parent = static_cast<int>(joints.size()) - 1;
        x.restOffset = s.joint(neck).restOffset / double(extra + 1);
        x.channels = s.joint(chest).channels;
        joints.push_back(x);
      }
  }
  return Skeleton::create(joints, s.canonicalFrame()).value();
}

TEST_CASE("IK: the envelope L D L' solve matches a dense Cholesky solve", "[ik]") {
  // J'J + lambda I of an upper body ordered as the solver orders it: two arms (4 columns each) that
  // share no target, then the spine (6 columns) that moves every target.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 14;
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(15, n);
  for (int r = 0; r < 15; ++r)
    for (int c = 0; c < n; ++c) {
      const bool leftRow = r < 6, rightRow = r >= 6 && r < 12;  // rows 12-14: the neck target
      const bool leftCol = c < 4, rightCol = c >= 4 && c < 8;
      if ((leftCol && !leftRow) || (rightCol && !rightRow)) continue;
      j(r, c) = u(rng);
    }
  const Eigen::MatrixXd a = j.transpose() * j + 0.1 * Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(n, [&](Eigen::Index) { return u(rng); });
  const Eigen::VectorXd expected = a.llt().solve(b);
  for (bool envelope : {true, false}) {
    int rowStart[n];
    for (int i = 0; i < n; ++i) rowStart[i] = envelope ? (i < 4 ? 0 : i < 8 ? 4 : 0) : 0;
    std::vector<double> packed(n * n, 0.0);
    for (int r = 0; r < n; ++r)
      for (int c = rowStart[r]; c <= r; ++c) packed[r * n + c] = a(r, c);
    Eigen::VectorXd x = b;
    REQUIRE(detail::ldltSolveInPlace(packed.data(), n, rowStart, x.data()));
    INFO("envelope " << envelope);
    CHECK((x - expected).cwiseAbs().maxCoeff() < 1e-12 * expected.cwiseAbs().maxCoeff());
  }
  // Not positive definite: reported, not solved.
  double bad[4] = {1.0, 0.0, 2.0, 1.0};  // [[1, 2], [2, 1]]
  int starts[2] = {0, 0};
  double rhs[2] = {1.0, 1.0};
  CHECK_FALSE(detail::ldltSolveInPlace(bad, 2, starts, rhs));
}

TEST_CASE("IK: the arrowhead solve (limbs folded into the trunk) matches a dense Cholesky solve", "[ik]") {
  // limbs x 4 columns that share no target with each other, then a trunk that moves every target:
  // the upper body (2 arms, 2 or 5 spine joints), an arm-only body, a leg (one limb, no trunk), and
  // trunks of 4 and 7 columns (not whole joints: scalar pivots there).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::pair<int, int> shapes[] = {{2, 6}, {2, 15}, {2, 0}, {1, 0}, {1, 3}, {1, 4}, {2, 7}};
  for (const auto& [limbs, trunk] : shapes) {
    const int n = limbs * detail::kLimbColumns + trunk, rows = 6 * limbs + 3;
    Eigen::MatrixXd j = Eigen::MatrixXd::Zero(rows, n);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < n; ++c) {
        const int rowLimb = r / 6, colLimb = c / detail::kLimbColumns;  // rowLimb == limbs: the trunk's own target
        if (colLimb < limbs && colLimb != rowLimb) continue;
        j(r, c) = u(rng);
      }
    const Eigen::MatrixXd a = j.transpose() * j + 0.1 * Eigen::MatrixXd::Identity(n, n);
    const Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(n, [&](Eigen::Index) { return u(rng); });
    const Eigen::VectorXd expected = a.llt().solve(b);
    std::vector<double> packed(n * n, -7.0);  // the upper triangle is never read
    for (int r = 0; r < n; ++r)
      for (int c = 0; c <= r; ++c) packed[r * n + c] = a(r, c);
    Eigen::VectorXd x = b;
    INFO(limbs << " limbs, trunk of " << trunk);
    REQUIRE(detail::arrowheadSolveInPlace(packed.data(), n, limbs, x.data()));
    CHECK((x - expected).cwiseAbs().maxCoeff() < 1e-12 * expected.cwiseAbs().maxCoeff());
  }
  // Not positive definite, in a limb (its last three columns; its first, below) and in the trunk
  // (3 x 3 pivots, scalar pivots): reported, not solved.
  for (const auto& [n, broken] : std::initializer_list<std::pair<int, int>>{{6, 1}, {6, 3}, {7, 6}, {6, 5}}) {
    std::vector<double> a(n * n, 0.0);
    for (int i = 0; i < n; ++i) a[i * n + i] = 1.0;
    a[broken * n + broken - 1] = 2.0;  // a 2 x 2 minor [[1, 2], [2, 1]]
    std::vector<double> rhs(n, 1.0);
    INFO("broken row " << broken);
    CHECK_FALSE(detail::arrowheadSolveInPlace(a.data(), n, 1, rhs.data()));
  }
  std::vector<double> negative(16, 0.0), rhs(4, 1.0);
  for (int i = 0; i < 4; ++i) negative[i * 4 + i] = i == 0 ? -1.0 : 1.0;
  CHECK_FALSE(detail::arrowheadSolveInPlace(negative.data(), 4, 1, rhs.data()));
}

// From `base`, a nearly undamped solver reaches the targets of `goal` (a pose of the same skeleton).
void checkLightlyDampedSolveReaches(const Skeleton& s, const Pose& base, const Pose& goal) {
  FullBodyIkSettings light;
  light.damping = 1e-6;
  auto solver = FullBodyIkSolver<Skeleton>::create(s, light);
  REQUIRE(solver.ok());
  FullBodyIkWorkspace ws;
  Pose out = base;
  const FullBodyIkReport rep = solver->solve(s, out.translations, out.rotations, targetsAt(frameOf(s, goal)), frameOf(s, base).heading, ws);
  INFO(rep.iterations << " iterations, residual " << rep.maxError);
  CHECK(rep.converged);
  CHECK(rep.hingeViolations == 0);
}

TEST_CASE("IK: a longer spine solves the same way; too many DOFs in one block is an error", "[ik]") {
  const BvhClip clip = makeSampleWalk();
  const Skeleton longer = withLongerSpine(clip.skeleton, 3);
  auto solver = FullBodyIkSolver<Skeleton>::create(longer);
  REQUIRE(solver.ok());
  CHECK(solver->dofCount() == (2 + 3) * 3 + 4 * (3 + 1));
  // Targets from a known pose of the longer skeleton: bend every spine joint a little, raise an arm.
  Pose base(longer.jointCount());
  const Pose orig = clip.pose(20);
  for (int j = 0, o = 0; j < longer.jointCount(); ++j) {
    const bool extra = longer.joint(j).name.rfind("SpineExtra", 0) == 0;
    base.translations[j] = extra ? longer.joint(j).restOffset : orig.translations[o];
    base.rotations[j] = extra ? Quat(1, 0, 0, 0) : orig.rotations[o];
    if (!extra) ++o;
  }
  Pose goal = base;
  for (int e = 0; e < 3; ++e) {
    const int j = longer.findJoint("SpineExtra" + std::to_string(e));
    goal.rotations[j] = axisAngle(Vec3(1, 0, 0), degToRad(6.0));
  }
  const int arm = longer.findJoint("UpperArm_L");
  goal.rotations[arm] = axisAngle(Vec3(0, 0, 1), degToRad(20.0)) * goal.rotations[arm];
  checkLightlyDampedSolveReaches(longer, base, goal);

  auto tooLong = FullBodyIkSolver<Skeleton>::create(withLongerSpine(clip.skeleton, 20));
  REQUIRE_FALSE(tooLong.ok());
  CHECK_THAT(tooLong.error().message, Catch::Contains("too many spine joints"));
}

TEST_CASE("IK: legs that hang from the spine (one coupled block) still solve", "[ik]") {
  // The spine joint then moves the ankles too, so J'J is one block: the arms stay limbs folded into
  // a trunk that now holds the spine and both legs.
  const BvhClip clip = makeSampleWalk();
  const Skeleton& s = clip.skeleton;
  std::vector<JointDesc> joints;
  for (int j = 0; j < s.jointCount(); ++j) joints.push_back(s.joint(j));
  const int spine = s.findJoint("Spine");
  Pose base = clip.pose(20);
  for (const char* name : {"UpperLeg_L", "UpperLeg_R"}) {
    const int hip = s.findJoint(name);
    joints[hip].parent = spine;
    joints[hip].restOffset -= joints[spine].restOffset;
    base.translations[hip] -= base.translations[spine];
  }
  const Skeleton coupled = Skeleton::create(joints, s.canonicalFrame()).value();
  Pose goal = base;
  goal.rotations[spine] = axisAngle(Vec3(1, 0, 0), degToRad(8.0)) * goal.rotations[spine];
  const int knee = coupled.findJoint("LowerLeg_R"), arm = coupled.findJoint("UpperArm_L");
  goal.rotations[knee] = axisAngle(Vec3(1, 0, 0), degToRad(15.0)) * goal.rotations[knee];
  goal.rotations[arm] = axisAngle(Vec3(0, 0, 1), degToRad(20.0)) * goal.rotations[arm];
  checkLightlyDampedSolveReaches(coupled, base, goal);
}

TEST_CASE("IK: the pelvis shift keeps the feet planted", "[ik][rules]") {
  const BvhClip clip = makeSampleWalk();
  const Skeleton& s = clip.skeleton;
  auto solver = FullBodyIkSolver<Skeleton>::create(s);
  REQUIRE(solver.ok());
  FullBodyIkWorkspace ws;
  ws.prepare(*solver);
  const Frame base = frameOf(s, clip.pose(33));
  RuleCoefficients c = kNeutralCoefficients;
  c[0] = 0.5;  // lower the pelvis by 0.04 s
  const RuleTargets t = applyHeuristicRules(base.local, c, Pad{-0.1f, -0.6f, -0.15f}, solver->bodyFactor());
  Pose out = base.pose;
  const FullBodyIkReport rep = solver->solve(s, out.translations, out.rotations, targetsFrom(t, base.heading), base.heading, ws);
  const Frame solved = frameOf(s, out);
  CHECK(solved.world[index(Role::kPelvis)].y == Approx(base.world[index(Role::kPelvis)].y - 0.04 * solver->bodyFactor()));
  INFO("IK residual " << rep.maxError << " m after " << rep.iterations << " iterations");
  CHECK(glm::length(solved.world[index(Role::kLeftAnkle)] - base.world[index(Role::kLeftAnkle)]) < 0.005);
  CHECK(glm::length(solved.world[index(Role::kRightAnkle)] - base.world[index(Role::kRightAnkle)]) < 0.005);
  CHECK(rep.hingeViolations == 0);
}

TEST_CASE("IK: neck pitch is absolute, positive looks up", "[ik][rules]") {
  const BvhClip clip = makeSampleWalk();
  const Skeleton& s = clip.skeleton;
  auto solver = FullBodyIkSolver<Skeleton>::create(s);
  REQUIRE(solver.ok());
  FullBodyIkWorkspace ws;
  ws.prepare(*solver);
  const Frame base = frameOf(s, clip.pose(10));
  const int head = s.findJoint("Head");
  auto headForwardUp = [&](double pitch) {
    Pose p = base.pose;
    solver->setNeckPitch(p.rotations, base.heading, pitch);
    const Frame f = frameOf(s, p);
    const Vec3 d = base.heading.toLocal(f.wp[head]) - base.heading.toLocal(f.wp[s.findJoint("Neck")]);
    return std::atan2(d.z, d.y);  // lean of the head forward from vertical
  };
  const double up = headForwardUp(0.2), level = headForwardUp(0.0), down = headForwardUp(-0.4);
  CHECK(up < level);
  CHECK(level < down);
  CHECK(level - up == Approx(0.2).margin(0.02));
  CHECK(down - level == Approx(0.4).margin(0.04));
  // Absolute: applying the same pitch twice gives the same pose.
  Pose a = base.pose;
  solver->setNeckPitch(a.rotations, base.heading, -0.3);
  Pose b = a;
  solver->setNeckPitch(b.rotations, base.heading, -0.3);
  CHECK(std::abs(glm::dot(a.rotations[s.findJoint("Neck")], b.rotations[s.findJoint("Neck")])) == Approx(1.0).margin(1e-12));
}

#include "no_allocation_scope.hpp"

TEST_CASE("IK: a solve allocates nothing once the workspace is prepared", "[ik][alloc]") {
  {
    // The detector itself: an Eigen heap allocation inside the scope must be caught.
    eemc_test::NoAllocationScope scope;
    CHECK_THROWS_AS(Eigen::MatrixXd(40, 40), eemc_test::EigenAssertion);
  }
  const BvhClip clip = makeSampleWalk();
  const Skeleton& s = clip.skeleton;
  auto solver = FullBodyIkSolver<Skeleton>::create(s);
  REQUIRE(solver.ok());
  FullBodyIkWorkspace ws;
  ws.prepare(*solver);
  const Frame base = frameOf(s, clip.pose(50));
  RuleCoefficients c = {0.8, 1.3, 1.2, 0.7, 1.1, 1.3, 0.6};
  const RuleTargets t = applyHeuristicRules(base.local, c, Pad{-0.6f, -0.4f, -0.3f}, solver->bodyFactor());
  const FullBodyIkTargets targets = targetsFrom(t, base.heading);
  Pose out = base.pose;
  eemc_test::NoAllocationScope scope;
  const FullBodyIkReport rep = solver->solve(s, out.translations, out.rotations, targets, base.heading, ws);
  solver->setNeckPitch(out.rotations, base.heading, t.neckPitch);
  CHECK(scope.allocations() == 0);
  CHECK(rep.iterations > 0);
}

TEST_CASE("IK: the stall tolerance stops a solve that only creeps toward unreachable targets", "[ik]") {
  const BvhClip clip = makeSampleWalk();
  const Skeleton& s = clip.skeleton;
  const Frame base = frameOf(s, clip.pose(20));
  // Wrists pulled in and elbows pushed out at once: no pose reaches both.
  const RuleTargets t = applyHeuristicRules(base.local, {1.0, 1.0, 0.5, 0.5, 1.5, 1.0, 1.0}, Pad{-0.6f, -0.4f, -0.3f}, 1.0);
  FullBodyIkSettings off, on;
  off.stallTolerance = 0.0;
  CHECK(on.stallTolerance == 1e-2);  // the default
  auto full = FullBodyIkSolver<Skeleton>::create(s, off).value();
  auto early = FullBodyIkSolver<Skeleton>::create(s, on).value();
  FullBodyIkWorkspace ws;
  ws.prepare(full);
  Pose a = base.pose, b = base.pose;
  const FullBodyIkReport ra = full.solve(s, a.translations, a.rotations, targetsFrom(t, base.heading), base.heading, ws);
  const FullBodyIkReport rb = early.solve(s, b.translations, b.rotations, targetsFrom(t, base.heading), base.heading, ws);
  INFO("full: " << ra.iterations << " iterations, residual " << ra.maxError << "; early: " << rb.iterations << ", " << rb.maxError);
  CHECK_FALSE(ra.converged);
  CHECK_FALSE(ra.stalled);
  CHECK(ra.iterations == off.maxIterations);
  CHECK(rb.stalled);
  CHECK(rb.iterations < ra.iterations);
  CHECK(rb.maxError >= ra.maxError - 1e-9);
  CHECK(rb.maxError < ra.maxError + 0.02);  // the creep it skips is worth under 2 cm
}

TEST_CASE("IK: an iteration limit per solve caps the settings' own, and equals a solver built with that cap", "[ik]") {
  const Skeleton s = makeSampleWalk().skeleton;
  const Frame base = frameOf(s, makeSampleWalk().pose(30));
  const RuleTargets t = applyHeuristicRules(base.local, {1.0, 1.0, 0.5, 0.5, 1.5, 1.0, 1.0}, Pad{-0.6f, -0.4f, -0.3f}, 1.0);
  const FullBodyIkTargets targets = targetsFrom(t, base.heading);
  FullBodyIkSettings full, capped;
  full.stallTolerance = capped.stallTolerance = 0.0;  // so the cap, not the stall rule, ends the solve
  capped.maxIterations = 7;
  auto solver = FullBodyIkSolver<Skeleton>::create(s, full).value();
  auto seven = FullBodyIkSolver<Skeleton>::create(s, capped).value();
  FullBodyIkWorkspace ws;
  ws.prepare(solver);
  Pose limited = base.pose, built = base.pose, unlimited = base.pose;
  const FullBodyIkReport rl = solver.solve(s, limited.translations, limited.rotations, targets, base.heading, ws, 7);
  const FullBodyIkReport rb = seven.solve(s, built.translations, built.rotations, targets, base.heading, ws);
  const FullBodyIkReport ru = solver.solve(s, unlimited.translations, unlimited.rotations, targets, base.heading, ws);
  CHECK(rl.iterations == 7);
  CHECK(rb.iterations == 7);
  CHECK(ru.iterations == full.maxIterations);
  CHECK(limited.rotations == built.rotations);
  CHECK(limited.translations == built.translations);
  CHECK(limited.rotations != unlimited.rotations);
  // A limit above the settings' cap changes nothing; 0 (or less) leaves only the analytic steps.
  Pose above = base.pose, none = base.pose;
  CHECK(solver.solve(s, above.translations, above.rotations, targets, base.heading, ws, 1000).iterations == full.maxIterations);
  CHECK(above.rotations == unlimited.rotations);
  CHECK(solver.solve(s, none.translations, none.rotations, targets, base.heading, ws, -3).iterations == 0);
  CHECK(none.rotations != base.pose.rotations);  // the pelvis shift and the law-of-cosines hinges still ran
}

TEST_CASE("IK: settings out of range are errors naming the field", "[ik][errors]") {
  const Skeleton s = makeSampleWalk().skeleton;
  auto expectError = [&](FullBodyIkSettings settings, const char* field) {
    auto solver = FullBodyIkSolver<Skeleton>::create(s, settings);
    REQUIRE_FALSE(solver.ok());
    CHECK(solver.error().code == ErrorCode::kInvalidArgument);
    CHECK_THAT(solver.error().message, Catch::Contains(field));
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  FullBodyIkSettings s1; s1.damping = 0.0; expectError(s1, "damping");
  FullBodyIkSettings s2; s2.damping = nan; expectError(s2, "damping");
  FullBodyIkSettings s3; s3.maxIterations = -1; expectError(s3, "maxIterations");
  FullBodyIkSettings s3b; s3b.maxIterations = kMaxFullBodyIkIterations + 1; expectError(s3b, "maxIterations");
  FullBodyIkSettings s4; s4.tolerance = -1e-3; expectError(s4, "tolerance");
  FullBodyIkSettings s5; s5.maxStepRadians = 0.0; expectError(s5, "maxStepRadians");
  FullBodyIkSettings s6; s6.stallTolerance = 1.0; expectError(s6, "stallTolerance");
  FullBodyIkSettings s7; s7.hingeMinFlexion = 1.0; s7.hingeMaxFlexion = 0.5; expectError(s7, "hingeMinFlexion must be in [0, hingeMaxFlexion], got 1.0");
  FullBodyIkSettings s8; s8.hingeMaxFlexion = 4.0; expectError(s8, "hingeMaxFlexion must be in [0, pi], got 4.0");
  FullBodyIkSettings ok; ok.maxIterations = 0;
  CHECK(FullBodyIkSolver<Skeleton>::create(s, ok).ok());
  ok.maxIterations = kMaxFullBodyIkIterations;
  CHECK(FullBodyIkSolver<Skeleton>::create(s, ok).ok());
}
