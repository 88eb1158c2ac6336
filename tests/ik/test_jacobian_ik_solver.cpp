// The spine's damped-least-squares chain solve (jacobian_ik_solver.hpp): meets reachable targets, takes
// the least turn, gives the same answer from any start and any cap, pulls unreachable targets in.
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/ik/jacobian_ik_solver.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/no_allocation_scope.hpp"

using namespace eemc;

namespace {

struct Chain {
  BvhClip clip = makeSampleWalk();
  const Skeleton& s = clip.skeleton;
  int pelvis = s.roleJoint(Role::kPelvis), neck = s.roleJoint(Role::kNeck);
  Pose pose = clip.pose(25);
  std::vector<Vec3> wp = std::vector<Vec3>(static_cast<std::size_t>(s.jointCount()));
  std::vector<Quat> wr = std::vector<Quat>(static_cast<std::size_t>(s.jointCount()));

  Vec3 neckOf(const Pose& p) {
    forwardKinematics(s, p, wp, wr);
    return wp[static_cast<std::size_t>(neck)];
  }
  // The pelvis' world transform (the chain's base), from `pose`.
  std::pair<Vec3, Quat> base() {
    forwardKinematics(s, pose, wp, wr);
    return {wp[static_cast<std::size_t>(pelvis)], wr[static_cast<std::size_t>(pelvis)]};
  }
};

double totalTurn(std::span<const Vec3> change) {
  double sum = 0.0;
  for (const Vec3& c : change) sum += glm::dot(c, c);
  return std::sqrt(sum);
}

}  // namespace

TEST_CASE("Jacobian IK: a reachable neck target is met, with the least turn of the spine", "[ik][spine]") {
  Chain c;
  auto solver = JacobianIkSolver<Skeleton>::create(c.s, c.pelvis, c.neck);
  REQUIRE(solver.ok());
  REQUIRE(solver->chain().size() == 2);  // Spine, Chest
  // A goal: bend the spine and the chest; its neck is reachable by construction.
  Pose goal = c.pose;
  const int spine = c.s.findJoint("Spine"), chest = c.s.findJoint("Chest");
  goal.rotations[spine] = axisAngle(glm::normalize(Vec3(1, 0.2, 0)), degToRad(12.0)) * goal.rotations[spine];
  goal.rotations[chest] = axisAngle(glm::normalize(Vec3(0.3, 0, 1)), degToRad(9.0)) * goal.rotations[chest];
  const Vec3 target = c.neckOf(goal);
  const auto [basePos, baseRot] = c.base();
  Pose out = c.pose;
  std::vector<Vec3> change(2, Vec3(0.0));
  const JacobianIkReport r = solver->solve(out.translations, out.rotations, basePos, baseRot, target, change);
  INFO(r.iterations << " iterations, error " << r.error);
  CHECK(r.converged);
  CHECK(r.pulledIn == 0.0);
  CHECK(r.error < 1e-5);  // the damping leaves a few micrometres
  CHECK(glm::length(c.neckOf(out) - target) < 1e-5);
  // The goal turned 21 degrees in all; the solve meets the same neck with less.
  const std::vector<Vec3> goalChange = {Vec3(degToRad(12.0)) * glm::normalize(Vec3(1, 0.2, 0)),
                                        Vec3(degToRad(9.0)) * glm::normalize(Vec3(0.3, 0, 1))};
  CHECK(totalTurn(change) < totalTurn(goalChange));
  // Nothing but the chain turned.
  for (int j = 0; j < c.s.jointCount(); ++j)
    if (j != spine && j != chest) CHECK(out.rotations[j] == c.pose.rotations[j]);
  // The neck where the input has it: no change at all.
  Pose same = c.pose;
  std::vector<Vec3> none(2, Vec3(0.0));
  CHECK(solver->solve(same.translations, same.rotations, basePos, baseRot, c.neckOf(c.pose), none).converged);
  CHECK(totalTurn(none) < 1e-9);
}

TEST_CASE("Jacobian IK: the answer does not depend on the warm start or the iteration cap", "[ik][spine]") {
  Chain c;
  JacobianIkSettings many;
  many.maxIterations = 1000;
  auto solver = JacobianIkSolver<Skeleton>::create(c.s, c.pelvis, c.neck).value();
  auto patient = JacobianIkSolver<Skeleton>::create(c.s, c.pelvis, c.neck, many).value();
  const auto [basePos, baseRot] = c.base();
  const Vec3 target = c.neckOf(c.pose) + Vec3(0.0, -0.03, 0.06);  // lean forward and down
  Pose cold = c.pose, warm = c.pose, capped = c.pose;
  std::vector<Vec3> coldChange(2, Vec3(0.0)), warmChange = {Vec3(0.1, -0.05, 0.02), Vec3(-0.08, 0.03, 0.1)}, patientChange(2, Vec3(0.0));
  const JacobianIkReport rc = solver.solve(cold.translations, cold.rotations, basePos, baseRot, target, coldChange);
  const JacobianIkReport rw = solver.solve(warm.translations, warm.rotations, basePos, baseRot, target, warmChange);
  const JacobianIkReport rp = patient.solve(capped.translations, capped.rotations, basePos, baseRot, target, patientChange);
  INFO("iterations cold " << rc.iterations << ", warm " << rw.iterations << ", patient " << rp.iterations);
  REQUIRE(rc.converged);
  REQUIRE(rw.converged);
  REQUIRE(rp.converged);
  for (int k = 0; k < 2; ++k) {
    CHECK(glm::length(coldChange[k] - warmChange[k]) < 1e-4);
    CHECK(glm::length(coldChange[k] - patientChange[k]) < 1e-4);
  }
  CHECK(glm::length(c.neckOf(cold) - c.neckOf(warm)) < 1e-5);
}

TEST_CASE("Jacobian IK: a per-call iteration limit equals a solver built with that cap, bit for bit", "[ik][spine]") {
  Chain c;
  auto solver = JacobianIkSolver<Skeleton>::create(c.s, c.pelvis, c.neck).value();
  const auto [basePos, baseRot] = c.base();
  const Vec3 target = c.neckOf(c.pose) + Vec3(0.0, -0.03, 0.06);
  Pose free = c.pose;
  std::vector<Vec3> freeChange(2, Vec3(0.0));
  const int needed = solver.solve(free.translations, free.rotations, basePos, baseRot, target, freeChange).iterations;
  REQUIRE(needed > 2);  // the limits below bind
  for (const int limit : {1, 2}) {
    JacobianIkSettings capped;
    capped.maxIterations = limit;
    auto built = JacobianIkSolver<Skeleton>::create(c.s, c.pelvis, c.neck, capped).value();
    Pose a = c.pose, b = c.pose;
    std::vector<Vec3> changeA(2, Vec3(0.0)), changeB(2, Vec3(0.0));
    const JacobianIkReport ra = solver.solve(a.translations, a.rotations, basePos, baseRot, target, changeA, limit);
    const JacobianIkReport rb = built.solve(b.translations, b.rotations, basePos, baseRot, target, changeB);
    CHECK(ra.iterations == limit);
    CHECK_FALSE(ra.converged);
    CHECK(rb.iterations == ra.iterations);
    CHECK(a.rotations == b.rotations);
    CHECK(changeA == changeB);
    CHECK(a.rotations != free.rotations);
  }
  // A limit at or above the solver's own cap changes nothing; 0 is no limit.
  for (const int limit : {0, solver.settings().maxIterations, 1000}) {
    Pose a = c.pose;
    std::vector<Vec3> change(2, Vec3(0.0));
    CHECK(solver.solve(a.translations, a.rotations, basePos, baseRot, target, change, limit).iterations == needed);
    CHECK(a.rotations == free.rotations);
  }
}

TEST_CASE("Jacobian IK: a target beyond the straightened chain is pulled in onto its reach", "[ik][spine]") {
  Chain c;
  auto solver = JacobianIkSolver<Skeleton>::create(c.s, c.pelvis, c.neck).value();
  const auto [basePos, baseRot] = c.base();
  const Vec3 neck = c.neckOf(c.pose);
  const Vec3 target = neck + 0.5 * glm::normalize(neck - basePos);  // half a metre straight out
  Pose out = c.pose;
  std::vector<Vec3> change(2, Vec3(0.0));
  const JacobianIkReport r = solver.solve(out.translations, out.rotations, basePos, baseRot, target, change);
  CHECK(r.pulledIn > 0.4);
  // It meets the pulled-in target (nearly: a straight chain is singular there, so the solve may use its
  // whole iteration bound without converging in the directions that do not move the neck).
  CHECK(r.error < 1e-3);
  CHECK(glm::length(c.neckOf(out) - target) == Approx(r.pulledIn).margin(1e-3));
}

TEST_CASE("Jacobian IK: a solve allocates nothing; bad settings and chains are errors naming the field", "[ik][spine][errors][alloc]") {
  Chain c;
  auto solver = JacobianIkSolver<Skeleton>::create(c.s, c.pelvis, c.neck).value();
  const auto [basePos, baseRot] = c.base();
  Pose out = c.pose;
  std::vector<Vec3> change(2, Vec3(0.0));
  const Vec3 target = c.neckOf(c.pose) + Vec3(0.02, -0.02, 0.04);
  {
    eemc_test::NoAllocationScope scope;
    solver.solve(out.translations, out.rotations, basePos, baseRot, target, change);
    CHECK(scope.allocations() == 0);
  }
  auto expectError = [&](JacobianIkSettings s, const char* field) {
    auto r = JacobianIkSolver<Skeleton>::create(c.s, c.pelvis, c.neck, s);
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains(field));
  };
  JacobianIkSettings s;
  s = {};
  s.damping = 0.0;
  expectError(s, "damping");
  s = {};
  s.tolerance = -1.0;
  expectError(s, "tolerance");
  s = {};
  s.maxIterations = 0;
  expectError(s, "maxIterations");
  s = {};
  s.maxIterations = 1001;
  expectError(s, "maxIterations");
  s = {};
  s.maxStepRadians = std::nan("");
  expectError(s, "maxStepRadians");
  s = {};
  s.reach = 1.5;
  expectError(s, "reach");
  // The end must descend from the base through at least one joint.
  CHECK_THAT(JacobianIkSolver<Skeleton>::create(c.s, c.neck, c.pelvis).error().message, Catch::Contains("does not descend"));
  CHECK_THAT(JacobianIkSolver<Skeleton>::create(c.s, c.s.findJoint("Chest"), c.neck).error().message, Catch::Contains("no joint lies between"));
}
