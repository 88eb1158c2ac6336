#pragma once
// Damped-least-squares IK over one chain of joints toward one position target: the spine between
// pelvis and neck, moved so that the neck meets the posture rules' neck target. Among the poses that
// meet the target it converges to the one closest to the input (the least total turn of the chain's
// joints): each iteration solves the linearised constraint for the smallest change from the input, not
// from the previous iterate, so the answer does not depend on where the iterations start or stop.
// Callers keep the previous frame's solution and start from it (a warm start: one or two iterations
// on a walk). Targets beyond the chain's reach are first pulled in along the line from the chain's
// first joint. Built once per skeleton; solve() never allocates.
#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include <eemc/core/math.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/core/result.hpp>
#include <eemc/core/skeleton_traits.hpp>

namespace eemc {

struct JacobianIkSettings {
  // mu of (J J' + mu L^2 I), L the body scale: keeps steps finite where the chain is nearly straight
  // (there it cannot shorten to first order). Larger values converge slower (each iteration closes
  // only sigma^2 / (sigma^2 + mu) of a direction whose singular value is sigma).
  double damping = 1e-6;
  double tolerance = 1e-5;       // converged when no joint's change moves by more than this (radians)
  int maxIterations = 50;        // a bound for pathological input, not a setting of the result
  double maxStepRadians = 0.35;  // trust region: no joint's change moves by more than this per iteration
  double reach = 0.995;          // targets beyond this fraction of the straight chain's length are pulled in
  // Every field, for the identity of a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.damping, s.tolerance, s.maxIterations, s.maxStepRadians, s.reach);
  }
};

struct JacobianIkReport {
  int iterations = 0;
  bool converged = false;
  double error = 0.0;     // metres from the (pulled-in) target after the solve
  double pulledIn = 0.0;  // metres the target was moved toward the chain to be reachable (0: it was)
};

// The most joints one chain may have: the solver keeps its per-iteration state on the stack.
inline constexpr std::size_t kMaxIkChainJoints = 16;

namespace detail {

// x with a x = rhs, for a 3x3 symmetric positive definite a: the adjugate.
inline Vec3 solveSymmetric3(const double (&a)[3][3], const Vec3& rhs) {
  const double c00 = a[1][1] * a[2][2] - a[1][2] * a[2][1], c01 = a[1][2] * a[2][0] - a[1][0] * a[2][2], c02 = a[1][0] * a[2][1] - a[1][1] * a[2][0];
  const double det = a[0][0] * c00 + a[0][1] * c01 + a[0][2] * c02;
  const double c11 = a[0][0] * a[2][2] - a[0][2] * a[2][0], c12 = a[0][2] * a[1][0] - a[0][0] * a[1][2], c22 = a[0][0] * a[1][1] - a[0][1] * a[1][0];
  return Vec3(c00 * rhs.x + c01 * rhs.y + c02 * rhs.z, c01 * rhs.x + c11 * rhs.y + c12 * rhs.z, c02 * rhs.x + c12 * rhs.y + c22 * rhs.z) / det;
}

}  // namespace detail

template <HumanoidSkeleton S>
class JacobianIkSolver {
 public:
  // The chain is every joint strictly between `base` and `effector` (effector must descend from base
  // through at least one joint). Neither base nor effector turns.
  static Result<JacobianIkSolver> create(const S& skeleton, int base, int effector, JacobianIkSettings settings = {}) {
    using T = SkeletonTraits<S>;
    if (!(settings.damping > 0.0 && std::isfinite(settings.damping)))
      return makeError(ErrorCode::kInvalidArgument, "JacobianIkSettings::damping must be finite and > 0, got " + std::to_string(settings.damping));
    if (!(settings.tolerance > 0.0 && std::isfinite(settings.tolerance)))
      return makeError(ErrorCode::kInvalidArgument,
                       "JacobianIkSettings::tolerance must be finite and > 0, got " + std::to_string(settings.tolerance));
    if (!(settings.maxIterations >= 1 && settings.maxIterations <= 1000))
      return makeError(ErrorCode::kInvalidArgument,
                       "JacobianIkSettings::maxIterations must be in [1, 1000], got " + std::to_string(settings.maxIterations));
    if (!(settings.maxStepRadians > 0.0 && settings.maxStepRadians <= kPi))
      return makeError(ErrorCode::kInvalidArgument,
                       "JacobianIkSettings::maxStepRadians must be in (0, pi], got " + std::to_string(settings.maxStepRadians));
    if (!(settings.reach > 0.0 && settings.reach <= 1.0))
      return makeError(ErrorCode::kInvalidArgument, "JacobianIkSettings::reach must be in (0, 1], got " + std::to_string(settings.reach));
    JacobianIkSolver solver;
    solver.settings_ = settings;
    solver.frame_ = canonicalFrameOf(skeleton);
    solver.base_ = base;
    solver.effector_ = effector;
    for (int p = T::parent(skeleton, effector); p >= 0 && p != base; p = T::parent(skeleton, p)) solver.chain_.push_back(p);
    int top = effector;
    while (top >= 0 && top != base) top = T::parent(skeleton, top);
    if (top != base) return makeError(ErrorCode::kValidationError, "IK: the chain's end joint does not descend from its base joint");
    if (solver.chain_.empty()) return makeError(ErrorCode::kValidationError, "IK: no joint lies between the chain's base and its end");
    if (solver.chain_.size() > kMaxIkChainJoints)
      return makeError(ErrorCode::kValidationError, "IK: " + std::to_string(solver.chain_.size()) +
                                                        " joints between the chain's base and its end; at most " + std::to_string(kMaxIkChainJoints));
    std::reverse(solver.chain_.begin(), solver.chain_.end());
    solver.bodyScale_ = bodyScaleOf(skeleton);
    return solver;
  }

  std::span<const int> chain() const { return chain_; }
  int base() const { return base_; }
  int effector() const { return effector_; }
  const JacobianIkSettings& settings() const { return settings_; }

  // rotations/translations: the whole pose (local, native). baseWorldPos/Rot: the base joint's world
  // transform (native). target: canonical (Y up, metres). change: one rotation vector per chain joint,
  // its turn from the input, in the joint's parent frame: the previous frame's answer on entry (zeros
  // for a cold start), this frame's on exit; the chain's rotations are set to exp(change) * input.
  // iterationLimit: at most this many iterations, when below settings().maxIterations (0: no extra
  // limit); a caller's per-character level of detail on a solver its characters share.
  JacobianIkReport solve(std::span<const Vec3> translations, std::span<Quat> rotations, const Vec3& baseWorldPos, const Quat& baseWorldRot,
                         const Vec3& target, std::span<Vec3> change, int iterationLimit = 0) const;

 private:
  // One solve's working state, on the stack: the chain's input rotations and current turns, and where
  // forward kinematics last put each joint.
  struct ChainState {
    std::span<const Vec3> translations;
    std::span<Quat> rotations;
    const Vec3& baseWorldPos;
    const Quat& baseWorldRot;
    std::array<Quat, kMaxIkChainJoints> input{}, parentWorld{}, turn{};
    std::array<Vec3, kMaxIkChainJoints> position{};
  };
  // The last iteration's step, for the extrapolation of a geometric tail.
  struct StepHistory {
    std::array<Vec3, kMaxIkChainJoints> previousStep{};
    bool previousValid = false;
  };

  std::size_t jointAt(std::size_t k) const { return static_cast<std::size_t>(chain_[k]); }
  Vec3 chainForward(ChainState& s) const;
  Vec3 reachableGoal(ChainState& s, const Vec3& target, JacobianIkReport& report) const;
  double leastChangeStep(const ChainState& s, const Vec3& goal, const Vec3& effector, std::array<Vec3, kMaxIkChainJoints>& step) const;
  void extrapolateTail(ChainState& s, const std::array<Vec3, kMaxIkChainJoints>& step, double scale, StepHistory& history) const;

  JacobianIkSettings settings_;
  CanonicalFrame frame_;
  int base_ = -1, effector_ = -1;
  std::vector<int> chain_;  // base side first
  double bodyScale_ = 1.0;
};

template <HumanoidSkeleton S>
JacobianIkReport JacobianIkSolver<S>::solve(std::span<const Vec3> translations, std::span<Quat> rotations, const Vec3& baseWorldPos,
                                            const Quat& baseWorldRot, const Vec3& target, std::span<Vec3> change, int iterationLimit) const {
  JacobianIkReport report;
  const std::size_t n = chain_.size();
  ChainState s{translations, rotations, baseWorldPos, baseWorldRot};
  for (std::size_t k = 0; k < n; ++k) {
    s.input[k] = rotations[jointAt(k)];
    s.turn[k] = quatFromRotationVector(change[k]);
  }
  const Vec3 goal = reachableGoal(s, target, report);
  Vec3 effector = chainForward(s);
  StepHistory history;
  const int maxIterations = iterationLimit > 0 ? std::min(iterationLimit, settings_.maxIterations) : settings_.maxIterations;
  for (report.iterations = 0; report.iterations < maxIterations; ++report.iterations) {
    std::array<Vec3, kMaxIkChainJoints> step{};
    const double largest = leastChangeStep(s, goal, effector, step);
    const double scale = largest > settings_.maxStepRadians ? settings_.maxStepRadians / largest : 1.0;
    for (std::size_t k = 0; k < n; ++k) s.turn[k] = glm::normalize(quatFromRotationVector(scale * step[k]) * s.turn[k]);
    extrapolateTail(s, step, scale, history);
    effector = chainForward(s);
    if (largest <= settings_.tolerance) {
      report.converged = true;
      ++report.iterations;
      break;
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    rotations[jointAt(k)] = glm::normalize(rotations[jointAt(k)]);
    change[k] = rotationVectorOf(s.turn[k]);
  }
  report.error = glm::length(goal - effector);
  return report;
}

// Forward kinematics along the chain with the current turns: sets the chain's rotations, each joint's
// position (canonical) and parent's world rotation; returns the effector (canonical).
template <HumanoidSkeleton S>
Vec3 JacobianIkSolver<S>::chainForward(ChainState& s) const {
  Vec3 p = s.baseWorldPos;
  Quat w = s.baseWorldRot;
  for (std::size_t k = 0; k < chain_.size(); ++k) {
    p += w * s.translations[jointAt(k)];
    s.position[k] = frame_.toCanonical(p);
    s.parentWorld[k] = w;
    const Quat q = s.turn[k] * s.input[k];
    s.rotations[jointAt(k)] = q;
    w = w * q;
  }
  return frame_.toCanonical(p + w * s.translations[static_cast<std::size_t>(effector_)]);
}

// Reach: the chain's first joint does not move; the rest can at most straighten out. A target is
// pulled in beyond `reach` of that length, but never closer than the input itself reaches (an input
// spine that is nearly straight already would otherwise have to bend to meet its own neck). Sets the
// first joint's position.
template <HumanoidSkeleton S>
Vec3 JacobianIkSolver<S>::reachableGoal(ChainState& s, const Vec3& target, JacobianIkReport& report) const {
  double length = 0.0;
  Vec3 inputEffector{0.0};
  {
    Vec3 p = s.baseWorldPos;
    Quat w = s.baseWorldRot;
    Vec3 previous{0.0};
    for (std::size_t k = 0; k < chain_.size(); ++k) {
      p += w * s.translations[jointAt(k)];
      const Vec3 c = frame_.toCanonical(p);
      if (k > 0) length += glm::length(c - previous);
      if (k == 0) s.position[0] = c;
      previous = c;
      w = w * s.input[k];
    }
    inputEffector = frame_.toCanonical(p + w * s.translations[static_cast<std::size_t>(effector_)]);
    length += glm::length(inputEffector - previous);
  }
  const double allowed = std::max(settings_.reach * length, glm::length(inputEffector - s.position[0]));
  Vec3 goal = target;
  const Vec3 fromRoot = target - s.position[0];
  const double distance = glm::length(fromRoot);
  if (distance > allowed && distance > 0.0) {
    goal = s.position[0] + (allowed / distance) * fromRoot;
    report.pulledIn = distance - allowed;
  }
  return goal;
}

// Linearised in a small extra turn d_k of each joint (world rotation vector, applied on the left of
// its change), the effector moves by sum_k d_k x r_k. The smallest total change xi (world rotation
// vectors of the changes) that meets the goal solves (J J' + mu) y = e + J xi, xi' = J' y; the
// step is d = xi' - xi. (The gradient of |change|^2 under a left turn is the change itself, so the
// fixed point is the least-turn pose.) A change's rotation vector is taken as twice its quaternion's
// vector part, 2 sin(angle / 2) along the axis: the same to third order, and no arctangent per
// iteration; "least turn" then weighs each joint's turn by 2 sin(angle / 2). Writes each joint's step
// (in its parent frame) and returns the largest step's length.
template <HumanoidSkeleton S>
double JacobianIkSolver<S>::leastChangeStep(const ChainState& s, const Vec3& goal, const Vec3& effector,
                                            std::array<Vec3, kMaxIkChainJoints>& step) const {
  const std::size_t n = chain_.size();
  const double mu = settings_.damping * bodyScale_ * bodyScale_;
  const Vec3 e = goal - effector;
  double a[3][3] = {{mu, 0, 0}, {0, mu, 0}, {0, 0, mu}};
  Vec3 rhs = e;
  std::array<Vec3, kMaxIkChainJoints> lever{}, xi{};
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 r = effector - s.position[k];
    lever[k] = r;
    const double rr = glm::dot(r, r);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) a[i][j] += (i == j ? rr : 0.0) - r[i] * r[j];
    const Quat& t = s.turn[k];
    xi[k] = frame_.directionToCanonical(s.parentWorld[k] * ((t.w < 0.0 ? -2.0 : 2.0) * Vec3(t.x, t.y, t.z)));
    rhs += glm::cross(xi[k], r);
  }
  const Vec3 y = detail::solveSymmetric3(a, rhs);
  double largest = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    step[k] = glm::conjugate(s.parentWorld[k]) * frame_.directionFromCanonical(glm::cross(lever[k], y) - xi[k]);
    largest = std::max(largest, glm::length(step[k]));
  }
  return largest;
}

// Once on the target, the iterates slide along the set of poses that meet it toward the least-turn
// one, shrinking by a steady ratio rho per step (the set is curved). When two successive steps
// point the same way with such a ratio, the rest of that geometric series, rho / (1 - rho) times the
// last step, is taken at once (Aitken's extrapolation); the next iterations correct what it misses.
template <HumanoidSkeleton S>
void JacobianIkSolver<S>::extrapolateTail(ChainState& s, const std::array<Vec3, kMaxIkChainJoints>& step, double scale, StepHistory& history) const {
  const std::size_t n = chain_.size();
  double along = 0.0, previousNorm = 0.0, norm = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    along += glm::dot(step[k], history.previousStep[k]);
    previousNorm += glm::dot(history.previousStep[k], history.previousStep[k]);
    norm += glm::dot(step[k], step[k]);
  }
  if (history.previousValid && scale == 1.0 && previousNorm > 0.0 && along > 0.95 * std::sqrt(norm * previousNorm)) {
    const double rho = std::sqrt(norm / previousNorm);
    if (rho > 0.3 && rho < 0.97) {
      const double extra = std::min(rho / (1.0 - rho), 30.0);
      for (std::size_t k = 0; k < n; ++k) s.turn[k] = glm::normalize(quatFromRotationVector(extra * step[k]) * s.turn[k]);
      history.previousValid = false;
    } else {
      history.previousValid = true;
    }
  } else {
    history.previousValid = scale == 1.0;
  }
  for (std::size_t k = 0; k < n; ++k) history.previousStep[k] = step[k];
}

}  // namespace eemc
