#pragma once
// Damped-least-squares IK for the rule targets (SPEC §8): neck, wrists, elbows and ankles as
// position targets, after a pelvis shift with the ankles held. Degrees of freedom: the spine joints
// between pelvis and neck, shoulders and hips (free, 3 DOF), elbows and knees (hinges with flexion
// limits). Stateless: each solve starts from the pose it is given. The solver is built once per
// skeleton; solve() works in a caller-owned workspace and never allocates.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <glm/geometric.hpp>

#include <eemc/heading_frame.hpp>
#include <eemc/pose.hpp>
#include <eemc/result.hpp>
#include <eemc/skeleton_traits.hpp>

namespace eemc {

struct IkSettings {
  double damping = 0.1;             // lambda added to the diagonal of J'J (errors in units of s metres)
  int maxIterations = 20;
  double tolerance = 1e-4;          // stop when every target is within tolerance * s metres
  double maxStepRadians = kPi / 4;  // no joint turns more than this in one iteration
  // Also stop when an iteration lowers the summed squared error by less than this fraction: rule
  // targets are often out of reach, and then the remaining iterations only creep (0 = never).
  double stallTolerance = 0.0;
  double hingeMinFlexion = 0.0;     // knees and elbows: no hyperextension ...
  double hingeMaxFlexion = degToRad(150.0);  // ... and no folding through the limb
};

enum class IkTargetId { kNeck, kLeftWrist, kRightWrist, kLeftElbow, kRightElbow, kLeftAnkle, kRightAnkle };
inline constexpr int kIkTargetCount = 7;

// Targets in the canonical frame (Y up, metres), world space.
struct IkTargets {
  Vec3 pelvis{0.0};  // where the pelvis goes before solving (g1)
  std::array<Vec3, kIkTargetCount> positions{};
};

struct IkReport {
  int iterations = 0;
  double maxError = 0.0;    // metres, after the last iteration
  bool converged = false;
  bool stalled = false;     // stopped by stallTolerance
  int hingeViolations = 0;  // knees/elbows outside their flexion range after the solve (expected 0)
};

class IkWorkspace;

template <HumanoidSkeleton S>
class JacobianIkSolver {
 public:
  static Result<JacobianIkSolver> create(const S& skeleton, IkSettings settings = {}) {
    using T = SkeletonTraits<S>;
    if (auto st = validateRoles(skeleton); !st) return st.error();
    JacobianIkSolver solver;
    solver.settings_ = settings;
    solver.jointCount_ = T::jointCount(skeleton);
    solver.frame_ = canonicalFrameOf(skeleton);
    solver.toCanonical_ = solver.frame_.rotationToCanonical();
    solver.bodyFactor_ = bodyScaleOf(skeleton) / kReferenceBodyScale;
    auto role = [&](Role r) { return T::roleJoint(skeleton, r); };
    solver.pelvis_ = role(Role::kPelvis);
    solver.neck_ = role(Role::kNeck);
    const Role effectorRoles[kIkTargetCount] = {Role::kNeck, Role::kLeftWrist, Role::kRightWrist, Role::kLeftElbow,
                                               Role::kRightElbow, Role::kLeftAnkle, Role::kRightAnkle};
    for (int t = 0; t < kIkTargetCount; ++t) solver.effectors_[t] = role(effectorRoles[t]);

    auto isAncestor = [&](int a, int j) {
      for (int p = T::parent(skeleton, j); p >= 0; p = T::parent(skeleton, p)) if (p == a) return true;
      return false;
    };
    // Spine: joints strictly between pelvis and neck.
    for (int p = T::parent(skeleton, solver.neck_); p >= 0 && p != solver.pelvis_; p = T::parent(skeleton, p)) {
      if (!isAncestor(solver.pelvis_, p)) return makeError(ErrorCode::kValidationError, "IK: the neck joint does not descend from the pelvis");
      solver.addDof(p, false, Vec3(0.0));
    }
    const Role limbs[4][3] = {{Role::kLeftShoulder, Role::kLeftElbow, Role::kLeftWrist},
                              {Role::kRightShoulder, Role::kRightElbow, Role::kRightWrist},
                              {Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle},
                              {Role::kRightHip, Role::kRightKnee, Role::kRightAnkle}};
    for (int l = 0; l < 4; ++l) {
      const int root = role(limbs[l][0]), mid = role(limbs[l][1]), end = role(limbs[l][2]);
      if (!isAncestor(root, mid) || !isAncestor(mid, end))
        return makeError(ErrorCode::kValidationError, std::string("IK: ") + std::string(roleName(limbs[l][0])) + ", " +
                                                          std::string(roleName(limbs[l][1])) + " and " + std::string(roleName(limbs[l][2])) +
                                                          " are not one chain");
      solver.addDof(root, false, Vec3(0.0));
      // Straight-limb fallback hinge axis in the heading frame: knees bend the foot back (-right),
      // elbows bring the hand forward (+right).
      solver.addDof(mid, true, l < 2 ? Vec3(1, 0, 0) : Vec3(-1, 0, 0));
      solver.hingeRoot_.push_back(root);
      solver.hingeChild_.push_back(end);
    }
    for (auto& d : solver.dofs_)
      for (int t = 0; t < kIkTargetCount; ++t) d.affects[t] = isAncestor(d.joint, solver.effectors_[t]);
    solver.findBlocks();
    return solver;
  }

  int dofCount() const { return dofColumns_; }
  int jointCount() const { return jointCount_; }
  double bodyFactor() const { return bodyFactor_; }
  const IkSettings& settings() const { return settings_; }

  // translations/rotations: the unmodified pose on entry, the solved pose on exit.
  IkReport solve(const S& skeleton, std::span<Vec3> translations, std::span<Quat> rotations, const IkTargets& targets,
                 const HeadingFrame& heading, IkWorkspace& ws) const;

  // Replaces the neck joint's pitch (about the heading frame's lateral axis, relative to the rest
  // pose) by `pitch` radians; positive looks up (SPEC §7 g6). Call after solve(). `weight` < 1
  // moves only that fraction of the way (slerp), for blending edits in and out.
  void setNeckPitch(const S& skeleton, std::span<const Vec3> translations, std::span<Quat> rotations, const HeadingFrame& heading,
                    double pitch, IkWorkspace& ws, double weight = 1.0) const;

 private:
  friend class IkWorkspace;
  struct Dof {
    int joint = -1;
    bool hinge = false;
    Vec3 fallbackAxis{0.0};  // hinges only, heading frame
    int column = 0;
    int block = 0;
    std::array<bool, kIkTargetCount> affects{};
  };
  // The legs share no degree of freedom with the upper body (the pelvis is not one), so J'J is block
  // diagonal: upper body (neck, wrists, elbows), left leg, right leg. Solving the blocks apart gives
  // the same step for a third of the work. Any other structure falls back to one block.
  void findBlocks() {
    const int targetGroup[kIkTargetCount] = {0, 0, 0, 0, 0, 1, 2};
    const int rowStart[3] = {0, 15, 18}, rowCount[3] = {15, 3, 3};
    int prevGroup = 0, colStart[3] = {0, 0, 0}, cols[3] = {0, 0, 0};
    bool ok = true;
    for (const Dof& d : dofs_) {
      int group = -1;
      for (int t = 0; t < kIkTargetCount; ++t) {
        if (!d.affects[t]) continue;
        if (group >= 0 && group != targetGroup[t]) ok = false;
        group = targetGroup[t];
      }
      if (group < 0 || group < prevGroup) { ok = false; break; }
      if (cols[group] == 0) colStart[group] = d.column;
      cols[group] += d.hinge ? 1 : 3;
      prevGroup = group;
    }
    blockCount_ = 0;
    targetBlock_.fill(0);
    if (ok) {
      int blockOfGroup[3] = {0, 0, 0};
      for (int g = 0; g < 3; ++g)
        if (cols[g] > 0) {
          blockOfGroup[g] = blockCount_;
          blocks_[blockCount_++] = {colStart[g], cols[g], rowStart[g], rowCount[g]};
        }
      for (int t = 0; t < kIkTargetCount; ++t) targetBlock_[t] = blockOfGroup[targetGroup[t]];
      for (Dof& d : dofs_)
        for (int t = 0; t < kIkTargetCount; ++t)
          if (d.affects[t]) d.block = targetBlock_[t];
    } else {
      blocks_[blockCount_++] = {0, dofColumns_, 0, 3 * kIkTargetCount};
      for (Dof& d : dofs_) d.block = 0;
    }
    for (int t = 0; t < kIkTargetCount; ++t) {
      targetColumns_[t].clear();
      for (const Dof& d : dofs_)  // ascending columns, so (i, j <= i) lands in the lower triangle
        if (d.affects[t])
          for (int a = 0; a < (d.hinge ? 1 : 3); ++a) targetColumns_[t].push_back(d.column + a);
    }
  }

  void addDof(int joint, bool hinge, Vec3 fallback) {
    Dof d;
    d.joint = joint;
    d.hinge = hinge;
    d.fallbackAxis = fallback;
    d.column = dofColumns_;
    dofColumns_ += hinge ? 1 : 3;
    dofs_.push_back(d);
  }
  Vec3 nativeToCanonicalDir(const Vec3& v) const { return toCanonical_ * v; }
  Vec3 canonicalToNativeDir(const Vec3& v) const { return glm::conjugate(toCanonical_) * v; }

  IkSettings settings_;
  int jointCount_ = 0;
  CanonicalFrame frame_;
  Quat toCanonical_{1, 0, 0, 0};
  double bodyFactor_ = 1.0;
  int pelvis_ = -1, neck_ = -1;
  std::array<int, kIkTargetCount> effectors_{};
  std::vector<Dof> dofs_;
  std::vector<int> hingeRoot_, hingeChild_;  // per hinge (in dof order): the limb's first and last joint
  struct Block {
    int col0 = 0, cols = 0, row0 = 0, rows = 0;
  };
  std::array<Block, 3> blocks_{};
  std::array<int, kIkTargetCount> targetBlock_{};
  std::array<std::vector<int>, kIkTargetCount> targetColumns_;  // columns that move each target
  int blockCount_ = 0;
  int dofColumns_ = 0;
};

// Scratch memory for one solve; size it once with prepare(), reuse every frame.
class IkWorkspace {
 public:
  template <HumanoidSkeleton S>
  void prepare(const JacobianIkSolver<S>& solver) {
    const int n = solver.jointCount(), d = solver.dofCount(), rows = 3 * kIkTargetCount;
    worldPos.resize(n);
    worldRot.resize(n);
    canonicalPos.resize(n);
    jacobian.setZero(rows, d);  // solve() writes only the cells a DOF can affect
    normal.resize(d, d);
    gradient.resize(d);
    error.resize(rows);
    hingeAxisLocal.assign(solver.dofs_.size(), Vec3(0.0));
    hingeAngle.assign(solver.dofs_.size(), 0.0);
    hingeLo.assign(solver.dofs_.size(), 0.0);
    hingeHi.assign(solver.dofs_.size(), 0.0);
  }
  bool fits(int joints, int dofs) const {
    return static_cast<int>(worldPos.size()) == joints && normal.rows() == dofs;
  }

  std::vector<Vec3> worldPos, canonicalPos;  // canonicalPos: worldPos in the canonical frame
  std::vector<Quat> worldRot;
  Eigen::MatrixXd jacobian, normal;
  Eigen::VectorXd gradient, error;
  std::vector<Vec3> hingeAxisLocal;  // per dof (hinges only): axis in the hinge's parent frame, native
  std::vector<double> hingeAngle, hingeLo, hingeHi;
};

namespace detail {

// Solves (L L') x = b in place for the symmetric positive definite n x n matrix whose lower triangle
// is stored row-major in a (overwritten by L). Returns false if a pivot is not positive.
inline bool choleskySolveInPlace(double* a, int n, double* b) {
  for (int i = 0; i < n; ++i) {
    double* ri = a + i * n;
    for (int j = 0; j <= i; ++j) {
      const double* rj = a + j * n;
      double sum = ri[j];
      for (int k = 0; k < j; ++k) sum -= ri[k] * rj[k];
      if (i == j) {
        if (!(sum > 0.0)) return false;
        ri[i] = std::sqrt(sum);
      } else {
        ri[j] = sum / rj[j];
      }
    }
  }
  for (int i = 0; i < n; ++i) {  // L y = b
    const double* ri = a + i * n;
    double sum = b[i];
    for (int k = 0; k < i; ++k) sum -= ri[k] * b[k];
    b[i] = sum / ri[i];
  }
  for (int i = n - 1; i >= 0; --i) {  // L' x = y
    double sum = b[i];
    for (int k = i + 1; k < n; ++k) sum -= a[k * n + i] * b[k];
    b[i] = sum / a[i * n + i];
  }
  return true;
}
inline double flexionAngle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u = b - a, v = c - b;
  const double nu = glm::length(u), nv = glm::length(v);
  if (nu < 1e-12 || nv < 1e-12) return 0.0;
  return std::acos(std::clamp(glm::dot(u, v) / (nu * nv), -1.0, 1.0));
}
}  // namespace detail

template <HumanoidSkeleton S>
IkReport JacobianIkSolver<S>::solve(const S& skeleton, std::span<Vec3> translations, std::span<Quat> rotations, const IkTargets& targets,
                                    const HeadingFrame& heading, IkWorkspace& ws) const {
  using T = SkeletonTraits<S>;
  IkReport report;
  if (!ws.fits(jointCount_, dofColumns_)) ws.prepare(*this);
  auto fk = [&] {
    forwardKinematics(skeleton, translations, rotations, ws.worldPos, ws.worldRot);
    for (int j = 0; j < jointCount_; ++j) ws.canonicalPos[j] = frame_.toCanonical(ws.worldPos[j]);
  };
  auto canon = [&](int j) -> const Vec3& { return ws.canonicalPos[j]; };
  fk();

  // g1: shift the pelvis joint, expressed in its parent's frame.
  {
    const Vec3 deltaNative = canonicalToNativeDir(targets.pelvis - canon(pelvis_)) / frame_.metresPerUnit;
    const int parent = T::parent(skeleton, pelvis_);
    translations[pelvis_] += parent >= 0 ? glm::conjugate(ws.worldRot[parent]) * deltaNative : deltaNative;
    fk();
  }

  // Hinge axes and flexion ranges from the seed pose; the range always contains the seed angle.
  for (std::size_t k = 0, h = 0; k < dofs_.size(); ++k) {
    const Dof& d = dofs_[k];
    if (!d.hinge) continue;
    const int parent = T::parent(skeleton, d.joint);
    // Flexion is measured on the role positions (hip-knee-ankle), whatever joints lie between.
    const Vec3 a = canon(hingeRoot_[h]), b = canon(d.joint), c = canon(hingeChild_[h]);
    ++h;
    Vec3 axis = glm::cross(b - a, c - b);
    const double len = glm::length(axis);
    const double angle = detail::flexionAngle(a, b, c);
    if (len < 1e-6 * glm::length(b - a) * glm::length(c - b) || angle < degToRad(2.0)) axis = heading.directionToWorld(d.fallbackAxis);
    else axis /= len;
    const Vec3 nativeAxis = canonicalToNativeDir(axis);
    ws.hingeAxisLocal[k] = parent >= 0 ? glm::conjugate(ws.worldRot[parent]) * nativeAxis : nativeAxis;
    ws.hingeAngle[k] = angle;
    ws.hingeLo[k] = std::min(settings_.hingeMinFlexion, angle);
    ws.hingeHi[k] = std::max(settings_.hingeMaxFlexion, angle);
  }

  // Limb lengths first: a nearly straight knee or elbow is a singularity for the Jacobian (no DOF
  // shortens the limb to first order), so set each hinge analytically, by the law of cosines, to the
  // flexion that puts the limb's end at its target's distance; the iterations then fix directions.
  for (std::size_t k = 0, h = 0; k < dofs_.size(); ++k) {
    const Dof& d = dofs_[k];
    if (!d.hinge) continue;
    const int end = hingeChild_[h], root = hingeRoot_[h];
    ++h;
    int target = -1;
    for (int t = 0; t < kIkTargetCount; ++t) if (effectors_[t] == end) target = t;
    if (target < 0) continue;
    const Vec3 a = canon(root), b = canon(d.joint), c = canon(end);
    const double upper = glm::length(b - a), lower = glm::length(c - b);
    const double reach = std::clamp(glm::length(targets.positions[target] - a), std::abs(upper - lower) + 1e-9, upper + lower - 1e-9);
    const double cosInterior = std::clamp((upper * upper + lower * lower - reach * reach) / (2.0 * upper * lower), -1.0, 1.0);
    const double wanted = std::clamp(kPi - std::acos(cosInterior), ws.hingeLo[k], ws.hingeHi[k]);
    rotations[d.joint] = glm::normalize(axisAngle(ws.hingeAxisLocal[k], wanted - ws.hingeAngle[k]) * rotations[d.joint]);
    ws.hingeAngle[k] = wanted;
  }
  fk();

  const double unit = 1.0 / bodyFactor_;  // work in units of s metres so damping means the same for every body
  const double tolerance = settings_.tolerance;
  double previousSquared = std::numeric_limits<double>::infinity();
  for (report.iterations = 0; report.iterations <= settings_.maxIterations; ++report.iterations) {
    double worst = 0.0, squared = 0.0;
    std::array<bool, 3> active{};  // blocks with a target out of tolerance; the others hold still
    for (int t = 0; t < kIkTargetCount; ++t) {
      const Vec3 e = (targets.positions[t] - canon(effectors_[t])) * unit;
      ws.error.segment<3>(3 * t) = Eigen::Vector3d(e.x, e.y, e.z);
      const double len = glm::length(e);
      worst = std::max(worst, len);
      squared += len * len;
      if (len > tolerance) active[targetBlock_[t]] = true;
    }
    report.maxError = worst * bodyFactor_;
    if (worst <= tolerance) { report.converged = true; break; }
    if (report.iterations == settings_.maxIterations) break;
    if (settings_.stallTolerance > 0.0 && previousSquared - squared < settings_.stallTolerance * previousSquared) {
      report.stalled = true;
      break;
    }
    previousSquared = squared;

    // Cells of DOFs that do not affect a target stay zero from prepare(); the rest are rewritten.
    for (std::size_t k = 0; k < dofs_.size(); ++k) {
      const Dof& d = dofs_[k];
      if (!active[d.block]) continue;
      const Vec3 pj = canon(d.joint);
      const int parent = T::parent(skeleton, d.joint);
      for (int t = 0; t < kIkTargetCount; ++t) {
        if (!d.affects[t]) continue;
        const Vec3 r = (canon(effectors_[t]) - pj) * unit;
        if (d.hinge) {
          const Vec3 axisNative = parent >= 0 ? ws.worldRot[parent] * ws.hingeAxisLocal[k] : ws.hingeAxisLocal[k];
          const Vec3 col = glm::cross(nativeToCanonicalDir(axisNative), r);
          ws.jacobian.block<3, 1>(3 * t, d.column) = Eigen::Vector3d(col.x, col.y, col.z);
        } else {
          for (int a = 0; a < 3; ++a) {
            Vec3 axis(0.0);
            axis[a] = 1.0;
            const Vec3 col = glm::cross(axis, r);
            ws.jacobian.block<3, 1>(3 * t, d.column + a) = Eigen::Vector3d(col.x, col.y, col.z);
          }
        }
      }
    }
    for (int b = 0; b < blockCount_; ++b) {
      const Block& blk = blocks_[b];
      auto step = ws.gradient.segment(blk.col0, blk.cols);
      if (!active[b]) { step.setZero(); continue; }
      // J'J and J'e from the non-zero 3-row pieces only: each target is moved by a few columns (an
      // arm's target never by the other arm), so this is a fraction of the dense product. The lower
      // triangle goes row-major into the front of ws.normal's storage, where a plain Cholesky
      // factorisation (J'J + lambda I is symmetric positive definite) solves it in place: at these
      // sizes (4-14 columns) Eigen's dynamic-size LLT and triangular solves cost more than the maths.
      const int n = blk.cols;
      double* N = ws.normal.data();
      double* g = ws.gradient.data() + blk.col0;
      std::fill(N, N + n * n, 0.0);
      std::fill(g, g + n, 0.0);
      const double* jac = ws.jacobian.data();
      const Eigen::Index ld = ws.jacobian.rows();
      for (int t = 0; t < kIkTargetCount; ++t) {
        if (targetBlock_[t] != b) continue;
        const double* e = ws.error.data() + 3 * t;
        const std::vector<int>& cols = targetColumns_[t];
        for (std::size_t i = 0; i < cols.size(); ++i) {
          const double* ji = jac + cols[i] * ld + 3 * t;
          double* row = N + (cols[i] - blk.col0) * n - blk.col0;
          g[cols[i] - blk.col0] += ji[0] * e[0] + ji[1] * e[1] + ji[2] * e[2];
          for (std::size_t j = 0; j <= i; ++j) {
            const double* jj = jac + cols[j] * ld + 3 * t;
            row[cols[j]] += ji[0] * jj[0] + ji[1] * jj[1] + ji[2] * jj[2];
          }
        }
      }
      for (int i = 0; i < n; ++i) N[i * n + i] += settings_.damping;
      if (!detail::choleskySolveInPlace(N, n, g)) std::fill(g, g + n, 0.0);  // cannot happen with lambda > 0
    }

    // Step clamp: scale the whole step so no joint turns more than maxStepRadians.
    double largest = 0.0;
    for (const Dof& d : dofs_)
      largest = std::max(largest, d.hinge ? std::abs(ws.gradient[d.column]) : ws.gradient.segment<3>(d.column).norm());
    const double scale = largest > settings_.maxStepRadians ? settings_.maxStepRadians / largest : 1.0;

    for (std::size_t k = 0; k < dofs_.size(); ++k) {
      const Dof& d = dofs_[k];
      const int parent = T::parent(skeleton, d.joint);
      const Quat parentRot = parent >= 0 ? ws.worldRot[parent] : Quat(1, 0, 0, 0);
      if (d.hinge) {
        const double wanted = ws.hingeAngle[k] + scale * ws.gradient[d.column];
        const double next = std::clamp(wanted, ws.hingeLo[k], ws.hingeHi[k]);
        const double step = next - ws.hingeAngle[k];
        ws.hingeAngle[k] = next;
        rotations[d.joint] = glm::normalize(axisAngle(ws.hingeAxisLocal[k], step) * rotations[d.joint]);
      } else {
        const Vec3 w(scale * ws.gradient[d.column], scale * ws.gradient[d.column + 1], scale * ws.gradient[d.column + 2]);
        const double angle = glm::length(w);
        if (angle < 1e-15) continue;
        const Vec3 axisNative = canonicalToNativeDir(w / angle);
        const Vec3 axisParent = glm::conjugate(parentRot) * axisNative;
        rotations[d.joint] = glm::normalize(axisAngle(axisParent, angle) * rotations[d.joint]);
      }
    }
    fk();
  }

  // Hinge limits hold by construction; count measured violations to prove it.
  for (std::size_t k = 0, h = 0; k < dofs_.size(); ++k) {
    const Dof& d = dofs_[k];
    if (!d.hinge) continue;
    const double angle = detail::flexionAngle(canon(hingeRoot_[h]), canon(d.joint), canon(hingeChild_[h]));
    ++h;
    if (angle < ws.hingeLo[k] - 1e-6 || angle > ws.hingeHi[k] + 1e-6) ++report.hingeViolations;
  }
  return report;
}

template <HumanoidSkeleton S>
void JacobianIkSolver<S>::setNeckPitch(const S& skeleton, std::span<const Vec3> translations, std::span<Quat> rotations,
                                       const HeadingFrame& heading, double pitch, IkWorkspace& ws, double weight) const {
  using T = SkeletonTraits<S>;
  if (!ws.fits(jointCount_, dofColumns_)) ws.prepare(*this);
  forwardKinematics(skeleton, translations, std::span<const Quat>(rotations.data(), rotations.size()), ws.worldPos, ws.worldRot);
  const int parent = T::parent(skeleton, neck_);
  const Vec3 lateralNative = canonicalToNativeDir(heading.right);
  const Vec3 axis = glm::normalize(parent >= 0 ? glm::conjugate(ws.worldRot[parent]) * lateralNative : lateralNative);
  // Swing-twist about the parent-frame axis: q = twist * swing; the twist is the current pitch.
  Quat q = glm::normalize(rotations[neck_]);
  const Vec3 v(q.x, q.y, q.z);
  const Vec3 proj = glm::dot(v, axis) * axis;
  Quat twist(q.w, proj.x, proj.y, proj.z);
  const double tn = glm::length(glm::dvec4(twist.w, twist.x, twist.y, twist.z));
  twist = tn > 1e-12 ? Quat(twist.w / tn, twist.x / tn, twist.y / tn, twist.z / tn) : Quat(1, 0, 0, 0);
  const Quat swing = glm::conjugate(twist) * q;
  const Quat pitched = glm::normalize(axisAngle(axis, pitch) * swing);
  rotations[neck_] = weight >= 1.0 ? pitched : glm::normalize(glm::slerp(q, pitched, std::clamp(weight, 0.0, 1.0)));
}

}  // namespace eemc
