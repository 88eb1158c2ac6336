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
#include <string>
#include <vector>

#include <Eigen/Core>
#include <glm/geometric.hpp>

#include <eemc/heading_frame.hpp>
#include <eemc/impl/symmetric_solve.hpp>
#include <eemc/pose.hpp>
#include <eemc/result.hpp>
#include <eemc/skeleton_traits.hpp>

namespace eemc {

struct FullBodyIkSettings {
  double damping = 0.1;             // lambda added to the diagonal of J'J (errors in units of s metres)
  int maxIterations = 20;
  double tolerance = 1e-4;          // stop when every target is within tolerance * s metres
  double maxStepRadians = kPi / 4;  // no joint turns more than this in one iteration
  // Also stop when an iteration lowers the summed squared error by less than this fraction (0 = never,
  // SPEC §8 as written). Rule targets are usually out of reach, and then the iterations after the
  // first few only creep: 1e-2 halves the mean iteration count, moves joints by 3 mm on average
  // (docs/performance.md) and leaves the closed loop's mean reduction where it was (docs/evaluation.md).
  double stallTolerance = 1e-2;
  double hingeMinFlexion = 0.0;     // knees and elbows: no hyperextension ...
  double hingeMaxFlexion = degToRad(150.0);  // ... and no folding through the limb
};

// A solve is bounded: more iterations than this is a settings error, not a long wait.
inline constexpr int kMaxFullBodyIkIterations = 1000;

enum class FullBodyIkTargetId { kNeck, kLeftWrist, kRightWrist, kLeftElbow, kRightElbow, kLeftAnkle, kRightAnkle };
inline constexpr int kFullBodyIkTargetCount = 7;

// Targets in the canonical frame (Y up, metres), world space.
struct FullBodyIkTargets {
  Vec3 pelvis{0.0};  // where the pelvis goes before solving (g1)
  std::array<Vec3, kFullBodyIkTargetCount> positions{};
};

struct FullBodyIkReport {
  int iterations = 0;
  double maxError = 0.0;    // metres, after the last iteration
  bool converged = false;
  bool stalled = false;     // stopped by stallTolerance
  int hingeViolations = 0;  // knees/elbows outside their flexion range after the solve (expected 0)
};

namespace detail {

inline double flexionAngle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u = b - a, v = c - b;
  const double nu = glm::length(u), nv = glm::length(v);
  if (nu < 1e-12 || nv < 1e-12) return 0.0;
  return std::acos(std::clamp(glm::dot(u, v) / (nu * nv), -1.0, 1.0));
}
}  // namespace detail

class FullBodyIkWorkspace;

template <HumanoidSkeleton S>
class FullBodyIkSolver {
 public:
  static Result<FullBodyIkSolver> create(const S& skeleton, FullBodyIkSettings settings = {}) {
    using T = SkeletonTraits<S>;
    if (auto st = validateRoles(skeleton); !st) return st.error();
    if (auto st = validate(settings); !st) return st.error();
    FullBodyIkSolver solver;
    solver.settings_ = settings;
    solver.jointCount_ = T::jointCount(skeleton);
    solver.frame_ = canonicalFrameOf(skeleton);
    solver.bodyFactor_ = bodyScaleOf(skeleton) / kReferenceBodyScale;
    auto role = [&](Role r) { return T::roleJoint(skeleton, r); };
    solver.pelvis_ = role(Role::kPelvis);
    solver.neck_ = role(Role::kNeck);
    const Role effectorRoles[kFullBodyIkTargetCount] = {Role::kNeck, Role::kLeftWrist, Role::kRightWrist, Role::kLeftElbow,
                                               Role::kRightElbow, Role::kLeftAnkle, Role::kRightAnkle};
    for (int t = 0; t < kFullBodyIkTargetCount; ++t) solver.effectors_[t] = role(effectorRoles[t]);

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
      solver.dofs_.back().limbRoot = root;
      solver.dofs_.back().limbEnd = end;
    }
    for (auto& d : solver.dofs_) {
      d.parent = T::parent(skeleton, d.joint);
      for (int t = 0; t < kFullBodyIkTargetCount; ++t) d.affects[t] = isAncestor(d.joint, solver.effectors_[t]);
    }
    solver.orderChildrenFirst(skeleton);
    solver.findBlocks();
    {
      std::vector<char> needed(solver.jointCount_, 0);
      auto need = [&](int j) { for (; j >= 0 && !needed[j]; j = T::parent(skeleton, j)) needed[j] = 1; };
      for (int e : solver.effectors_) need(e);
      for (const Dof& d : solver.dofs_) need(d.limbEnd >= 0 ? d.limbEnd : d.joint);
      std::vector<char> isParent(solver.jointCount_, 0);
      for (int j = 0; j < solver.jointCount_; ++j)
        if (needed[j] && T::parent(skeleton, j) >= 0) isParent[T::parent(skeleton, j)] = 1;
      for (int j = 0; j < solver.jointCount_; ++j)
        if (needed[j]) solver.solvedJoints_.push_back({j, T::parent(skeleton, j), isParent[j] != 0});
    }
    for (int p = T::parent(skeleton, solver.neck_); p >= 0; p = T::parent(skeleton, p)) solver.neckAncestors_.push_back(p);
    std::reverse(solver.neckAncestors_.begin(), solver.neckAncestors_.end());
    for (int b = 0; b < solver.blockCount_; ++b)
      if (solver.blocks_[b].cols > detail::kMaxBlockColumns)
        return makeError(ErrorCode::kValidationError, "IK: " + std::to_string(solver.blocks_[b].cols) + " degrees of freedom in one block; at most " +
                                                          std::to_string(detail::kMaxBlockColumns) + " (too many spine joints)");
    return solver;
  }

  // Each field in the range its comment gives; the error names the first that is not.
  static Status validate(const FullBodyIkSettings& s) {
    auto bad = [](const char* field, const std::string& rule, double v) {
      return Status(makeError(ErrorCode::kInvalidArgument, std::string("FullBodyIkSettings::") + field + " must be " + rule + ", got " + std::to_string(v)));
    };
    if (!(s.damping > 0.0 && std::isfinite(s.damping))) return bad("damping", "finite and > 0", s.damping);
    if (!(s.maxIterations >= 0 && s.maxIterations <= kMaxFullBodyIkIterations)) return bad("maxIterations", "in [0, " + std::to_string(kMaxFullBodyIkIterations) + "]", s.maxIterations);
    if (!(s.tolerance >= 0.0 && std::isfinite(s.tolerance))) return bad("tolerance", "finite and >= 0", s.tolerance);
    if (!(s.maxStepRadians > 0.0 && std::isfinite(s.maxStepRadians))) return bad("maxStepRadians", "finite and > 0", s.maxStepRadians);
    if (!(s.stallTolerance >= 0.0 && s.stallTolerance < 1.0)) return bad("stallTolerance", "in [0, 1)", s.stallTolerance);
    if (!(s.hingeMaxFlexion >= 0.0 && s.hingeMaxFlexion <= kPi)) return bad("hingeMaxFlexion", "in [0, pi]", s.hingeMaxFlexion);
    if (!(s.hingeMinFlexion >= 0.0 && s.hingeMinFlexion <= s.hingeMaxFlexion))
      return bad("hingeMinFlexion", "in [0, hingeMaxFlexion]", s.hingeMinFlexion);
    return {};
  }

  int dofCount() const { return dofColumns_; }
  int jointCount() const { return jointCount_; }
  double bodyFactor() const { return bodyFactor_; }
  const FullBodyIkSettings& settings() const { return settings_; }

  // translations/rotations: the unmodified pose on entry, the solved pose on exit. At most
  // min(iterationLimit, settings().maxIterations) iterations (clamped at 0: only the pelvis shift and
  // the analytic limb lengths), so characters sharing one solver can run at different levels of detail.
  FullBodyIkReport solve(const S& skeleton, std::span<Vec3> translations, std::span<Quat> rotations, const FullBodyIkTargets& targets,
                 const HeadingFrame& heading, FullBodyIkWorkspace& ws, int iterationLimit = std::numeric_limits<int>::max()) const;

  // Replaces the neck joint's pitch (about the heading frame's lateral axis, relative to the rest
  // pose) by `pitch` radians; positive looks up (SPEC §7 g6). Call after solve(). `weight` < 1
  // moves only that fraction of the way (slerp), for blending edits in and out. Reads the neck's
  // ancestors' rotations only.
  void setNeckPitch(std::span<Quat> rotations, const HeadingFrame& heading, double pitch, double weight = 1.0) const;

 private:
  friend class FullBodyIkWorkspace;
  struct Dof {
    int joint = -1;
    bool hinge = false;
    Vec3 fallbackAxis{0.0};  // hinges only, heading frame
    int column = 0;
    int block = 0;
    int parent = -1;                  // the joint's parent (cached: the skeleton adapter may be slower)
    int limbRoot = -1, limbEnd = -1;  // hinges: the limb's first and last joint (hip-knee-ankle)
    std::array<bool, kFullBodyIkTargetCount> affects{};
  };
  // Which block each target belongs to when the structure allows blocks: upper body, left leg, right leg.
  static constexpr int kTargetGroup[kFullBodyIkTargetCount] = {0, 0, 0, 0, 0, 1, 2};
  // Columns in skeleton post-order (a joint after everything below it), upper body before the legs.
  // Eliminating a limb's joints before the spine it hangs from creates no fill-in, and the two arms'
  // rows never meet: J'J takes the arrowhead shape (limbs, then the trunk) of arrowheadSolveInPlace.
  void orderChildrenFirst(const S& skeleton) {
    using T = SkeletonTraits<S>;
    std::vector<std::vector<int>> children(jointCount_);
    std::vector<int> roots, post(jointCount_, 0);
    for (int j = 0; j < jointCount_; ++j) (T::parent(skeleton, j) >= 0 ? children[T::parent(skeleton, j)] : roots).push_back(j);
    // The neck's own branch last among its siblings: spine joints above the arms' branch point (a
    // chest - upper chest - neck chain) then come after the arms, which stay limbs of the arrowhead.
    std::vector<char> holdsNeck(jointCount_, 0);
    for (int j = neck_; j >= 0; j = T::parent(skeleton, j)) holdsNeck[j] = 1;
    for (auto& list : children) std::stable_partition(list.begin(), list.end(), [&](int c) { return !holdsNeck[c]; });
    int next = 0;
    std::vector<std::pair<int, std::size_t>> stack;  // (joint, children visited)
    for (int r : roots) {
      stack.push_back({r, 0});
      while (!stack.empty()) {
        auto& [j, c] = stack.back();
        if (c < children[j].size()) {
          const int child = children[j][c++];
          stack.push_back({child, 0});
        } else {
          post[j] = next++;
          stack.pop_back();
        }
      }
    }
    auto group = [](const Dof& d) {  // a leg's DOFs by their ankle target, the rest with the upper body
      for (int t = 0; t < kFullBodyIkTargetCount; ++t)
        if (d.affects[t] && kTargetGroup[t] > 0) return kTargetGroup[t];
      return 0;
    };
    std::stable_sort(dofs_.begin(), dofs_.end(), [&](const Dof& a, const Dof& b) {
      return group(a) != group(b) ? group(a) < group(b) : post[a.joint] < post[b.joint];
    });
    dofColumns_ = 0;
    for (Dof& d : dofs_) {
      d.column = dofColumns_;
      dofColumns_ += d.hinge ? 1 : 3;
    }
  }
  // The legs share no degree of freedom with the upper body (the pelvis is not one), so J'J is block
  // diagonal: upper body (neck, wrists, elbows), left leg, right leg. Solving the blocks apart gives
  // the same step for a third of the work. Any other structure falls back to one block.
  void findBlocks() {
    int prevGroup = 0, colStart[3] = {0, 0, 0}, cols[3] = {0, 0, 0};
    bool ok = true;
    for (const Dof& d : dofs_) {
      int group = -1;
      for (int t = 0; t < kFullBodyIkTargetCount; ++t) {
        if (!d.affects[t]) continue;
        if (group >= 0 && group != kTargetGroup[t]) ok = false;
        group = kTargetGroup[t];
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
          blocks_[blockCount_++] = {colStart[g], cols[g]};
        }
      for (int t = 0; t < kFullBodyIkTargetCount; ++t) targetBlock_[t] = blockOfGroup[kTargetGroup[t]];
      for (Dof& d : dofs_)
        for (int t = 0; t < kFullBodyIkTargetCount; ++t)
          if (d.affects[t]) d.block = targetBlock_[t];
    } else {
      blocks_[blockCount_++] = {0, dofColumns_};
      for (Dof& d : dofs_) d.block = 0;
    }
    for (int b = 0, offset = 0; b < blockCount_; ++b) {
      blockOffset_[b] = offset;
      offset += blocks_[b].cols * blocks_[b].cols;
    }
    rowStart_.resize(dofColumns_);
    for (const Dof& d : dofs_)
      for (int a = 0; a < (d.hinge ? 1 : 3); ++a) rowStart_[d.column + a] = d.column + a - blocks_[d.block].col0;
    std::array<std::vector<int>, kFullBodyIkTargetCount> targetDofs;  // DOFs that move each target
    for (int t = 0; t < kFullBodyIkTargetCount; ++t) {
      for (std::size_t k = 0; k < dofs_.size(); ++k)  // ascending columns
        if (dofs_[k].affects[t]) targetDofs[t].push_back(static_cast<int>(k));
      if (targetDofs[t].empty()) continue;
      // Columns moved by one target all meet in J'J; row c can start no later than the first of them.
      const int first = dofs_[targetDofs[t].front()].column - blocks_[targetBlock_[t]].col0;
      for (int k : targetDofs[t])
        for (int a = 0; a < (dofs_[k].hinge ? 1 : 3); ++a) {
          int& start = rowStart_[dofs_[k].column + a];
          start = std::min(start, first);
        }
    }
    // Arrowhead: leading limbs (a hinge, then a free joint: kLimbColumns columns) whose rows start at
    // the limb (no coupling to the columns before), then the rest; the rest is solved densely, so its
    // rows may start anywhere.
    std::vector<char> hingeColumn(dofColumns_, 0), freeColumn(dofColumns_, 0);
    for (const Dof& d : dofs_) (d.hinge ? hingeColumn : freeColumn)[d.column] = 1;
    for (int b = 0; b < blockCount_; ++b) {
      Block& blk = blocks_[b];
      const int* start = rowStart_.data() + blk.col0;
      auto isLimb = [&](int c) {
        return c + detail::kLimbColumns <= blk.cols && hingeColumn[blk.col0 + c] && freeColumn[blk.col0 + c + 1] &&
               std::all_of(start + c, start + c + detail::kLimbColumns, [c](int s) { return s == c; });
      };
      int c = 0;
      while (isLimb(c)) c += detail::kLimbColumns;
      blk.limbs = c / detail::kLimbColumns;
    }
    // One lever slot per (target, DOF that moves it), and each block's pairs of slots that share a
    // target, sorted by kind: the J'J loop then runs without looking anything up or branching.
    slots_.clear();
    for (auto& kinds : pairs_) for (auto& list : kinds) list.clear();
    for (int t = 0; t < kFullBodyIkTargetCount; ++t) {
      const int first = static_cast<int>(slots_.size());
      const Block& blk = blocks_[targetBlock_[t]];
      for (int k : targetDofs[t])
        slots_.push_back({t, k, dofs_[k].column - blk.col0, dofs_[k].hinge, targetBlock_[t], effectors_[t], dofs_[k].joint, dofs_[k].column});
      for (int i = first; i < static_cast<int>(slots_.size()); ++i)
        for (int j = first; j <= i; ++j) {  // columns ascend along a target's slots: (i, j) is in the lower triangle
          const LeverSlot &si = slots_[i], &sj = slots_[j];
          const int n = blk.cols, offset = si.column * n + sj.column;
          auto& kinds = pairs_[targetBlock_[t]];
          if (si.hinge && sj.hinge) kinds[kHingeHinge].push_back({i, j, offset, 0});
          else if (si.hinge) kinds[kFreeHinge].push_back({j, i, offset, 1});  // a row of three
          else if (sj.hinge) kinds[kFreeHinge].push_back({i, j, offset, n});  // a column of three
          else kinds[kFreeFree].push_back({i, j, offset, 0});
        }
    }
    // The first pair to reach its J'J cells stores, the later ones add (all first pairs go before the
    // rest, each list keeping its order, so every cell sums in the same order). A block whose solve
    // reads only cells some pair writes then needs no clearing each iteration.
    for (int b = 0; b < blockCount_; ++b) {
      Block& blk = blocks_[b];
      const int n = blk.cols;
      std::vector<char> written(static_cast<std::size_t>(n) * n, 0);
      for (int kind = 0; kind < 3; ++kind) {
        std::vector<SlotPair>& list = pairs_[b][kind];
        std::vector<SlotPair> first, rest;
        for (const SlotPair& p : list) {
          const bool isFirst = !written[p.offset];
          (isFirst ? first : rest).push_back(p);
          if (!isFirst) continue;
          if (kind == kFreeFree)
            for (int a = 0; a < 3; ++a) std::fill_n(written.begin() + p.offset + a * n, 3, 1);
          else if (kind == kFreeHinge)
            for (int a = 0; a < 3; ++a) written[p.offset + a * p.stride] = 1;
          else
            written[p.offset] = 1;
        }
        firstPairs_[b][kind] = static_cast<int>(first.size());
        list = first;
        list.insert(list.end(), rest.begin(), rest.end());
      }
      bool unwritten = false;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) {
          const bool read = blk.limbs > 0 ? detail::arrowheadReads(i, j, blk.limbs) : j >= rowStart_[blk.col0 + i];
          if (read && !written[static_cast<std::size_t>(i) * n + j]) unwritten = true;
        }
      blk.clearEachIteration = unwritten;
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
  Vec3 nativeToCanonicalDir(const Vec3& v) const { return frame_.directionToCanonical(v); }
  Vec3 canonicalToNativeDir(const Vec3& v) const { return frame_.directionFromCanonical(v); }

  FullBodyIkSettings settings_;
  int jointCount_ = 0;
  CanonicalFrame frame_;
  double bodyFactor_ = 1.0;
  int pelvis_ = -1, neck_ = -1;
  std::array<int, kFullBodyIkTargetCount> effectors_{};
  std::vector<Dof> dofs_;
  struct Block {
    int col0 = 0, cols = 0;  // its columns of J'J
    int limbs = 0;  // > 0: J'J has the arrowhead shape (limbs, then the trunk) that arrowheadSolveInPlace takes
    bool clearEachIteration = true;  // the solve reads J'J cells that no pair writes
  };
  std::array<Block, 3> blocks_{};
  std::array<int, kFullBodyIkTargetCount> targetBlock_{};
  std::array<int, 3> blockOffset_{};                         // where each block's J'J lives in ws.normal
  struct JointLink {
    int joint, parent;
    bool hasSolvedChild;  // its world rotation is read (by a child, or a DOF's step); a leaf needs only its position
  };
  std::vector<int> neckAncestors_;       // root first
  std::vector<JointLink> solvedJoints_;  // ascending: the targets' and DOFs' joints and their ancestors
  struct LeverSlot {
    int target, dof, column;  // column: block-local
    bool hinge;
    int block, effector, joint, gradientIndex;  // cached: targetBlock_[target], effectors_[target], the DOF's joint and column
  };
  struct SlotPair {
    int i, j;    // slots of one target; kFreeHinge: i the free joint, j the hinge
    int offset;  // of J'J cell (row of i, column of j) in the block's storage
    int stride;  // kFreeHinge: between the three cells
  };
  enum PairKind { kFreeFree, kFreeHinge, kHingeHinge };
  std::vector<LeverSlot> slots_;
  std::array<std::array<std::vector<SlotPair>, 3>, 3> pairs_;  // per block, per kind: the first to reach their cells, then the rest
  std::array<std::array<int, 3>, 3> firstPairs_{};
  std::vector<int> rowStart_;  // per column: the first column of its block's row that can be non-zero, block-local
  int blockCount_ = 0;
  int dofColumns_ = 0;
};

// Scratch memory for one solve; size it once with prepare(), reuse every frame.
class FullBodyIkWorkspace {
 public:
  template <HumanoidSkeleton S>
  void prepare(const FullBodyIkSolver<S>& solver) {
    const int n = solver.jointCount(), d = solver.dofCount();
    worldPos.resize(n);
    worldRot.resize(n);
    canonicalPos.resize(n);
    normal.resize(d, d);  // holds every block's J'J side by side (the squares of the parts fit in the whole)
    gradient.resize(d);
    lever.assign(solver.slots_.size(), Vec3(0.0));
    hingeColumn.assign(solver.slots_.size(), Vec3(0.0));
    hingeAxisCanonical.assign(solver.dofs_.size(), Vec3(0.0));
    moved.assign(n, 0);
    hingeAxisLocal.assign(solver.dofs_.size(), Vec3(0.0));
    hingeAngle.assign(solver.dofs_.size(), 0.0);
    hingeLo.assign(solver.dofs_.size(), 0.0);
    hingeHi.assign(solver.dofs_.size(), 0.0);
  }
  bool fits(int joints, int dofs, std::size_t slots) const {
    return static_cast<int>(worldPos.size()) == joints && normal.rows() == dofs && lever.size() == slots;
  }

  std::vector<Vec3> worldPos, canonicalPos;  // canonicalPos: worldPos in the canonical frame
  std::vector<Quat> worldRot;  // kept only where a solved joint hangs below (leaves like the hands need no rotation)
  Eigen::MatrixXd normal;
  Eigen::VectorXd gradient;
  std::array<Vec3, kFullBodyIkTargetCount> error{};  // per target, in units of s metres
  std::vector<Vec3> lever, hingeColumn;      // per lever slot (target, DOF): effector - joint, axis x lever
  std::vector<Vec3> hingeAxisCanonical;      // per dof (hinges only): this iteration's axis, canonical frame
  std::vector<char> moved;                   // per joint: turned (or below a turned joint) this iteration
  std::vector<Vec3> hingeAxisLocal;  // per dof (hinges only): axis in the hinge's parent frame, native
  std::vector<double> hingeAngle, hingeLo, hingeHi;
};


template <HumanoidSkeleton S>
FullBodyIkReport FullBodyIkSolver<S>::solve(const S& skeleton, std::span<Vec3> translations, std::span<Quat> rotations, const FullBodyIkTargets& targets,
                                    const HeadingFrame& heading, FullBodyIkWorkspace& ws, int iterationLimit) const {
  using T = SkeletonTraits<S>;
  FullBodyIkReport report;
  const int maxIterations = std::clamp(iterationLimit, 0, settings_.maxIterations);
  if (!ws.fits(jointCount_, dofColumns_, slots_.size())) ws.prepare(*this);
  // Visits the joints marked in ws.moved and those below them, among the joints the targets and
  // DOFs depend on (the only ones solve() reads), parents first; clears the marks.
  auto forMoved = [&](auto&& visit) {
    for (const auto [j, p, hasSolvedChild] : solvedJoints_) {
      if (p >= 0 && ws.moved[p]) ws.moved[j] = 1;
      if (ws.moved[j]) visit(j, p, hasSolvedChild);
    }
    for (const JointLink& l : solvedJoints_) ws.moved[l.joint] = 0;
  };
  auto updateMoved = [&] {  // forward kinematics for what moved
    forMoved([&](int j, int p, bool hasSolvedChild) {
      ws.worldPos[j] = p >= 0 ? ws.worldPos[p] + ws.worldRot[p] * translations[j] : translations[j];
      if (hasSolvedChild) ws.worldRot[j] = p >= 0 ? ws.worldRot[p] * rotations[j] : rotations[j];
      ws.canonicalPos[j] = frame_.toCanonical(ws.worldPos[j]);
    });
  };
  auto canon = [&](int j) -> const Vec3& { return ws.canonicalPos[j]; };
  for (const JointLink& l : solvedJoints_) ws.moved[l.joint] = 1;
  updateMoved();

  // g1: shift the pelvis joint, expressed in its parent's frame. Everything below it moves by the
  // same offset and turns not at all.
  {
    const Vec3 deltaCanonical = targets.pelvis - canon(pelvis_);
    const Vec3 deltaNative = canonicalToNativeDir(deltaCanonical) / frame_.metresPerUnit;
    const int parent = T::parent(skeleton, pelvis_);
    translations[pelvis_] += parent >= 0 ? glm::conjugate(ws.worldRot[parent]) * deltaNative : deltaNative;
    ws.moved[pelvis_] = 1;
    forMoved([&](int j, int, bool) {
      ws.worldPos[j] += deltaNative;
      ws.canonicalPos[j] += deltaCanonical;
    });
  }

  // Hinge axes and flexion ranges from the seed pose; the range always contains the seed angle.
  for (std::size_t k = 0; k < dofs_.size(); ++k) {
    const Dof& d = dofs_[k];
    if (!d.hinge) continue;
    const int parent = T::parent(skeleton, d.joint);
    // Flexion is measured on the role positions (hip-knee-ankle), whatever joints lie between.
    const Vec3 a = canon(d.limbRoot), b = canon(d.joint), c = canon(d.limbEnd);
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
  for (std::size_t k = 0; k < dofs_.size(); ++k) {
    const Dof& d = dofs_[k];
    if (!d.hinge) continue;
    const int end = d.limbEnd, root = d.limbRoot;
    int target = -1;
    for (int t = 0; t < kFullBodyIkTargetCount; ++t) if (effectors_[t] == end) target = t;
    if (target < 0) continue;
    const Vec3 a = canon(root), b = canon(d.joint), c = canon(end);
    const double upper = glm::length(b - a), lower = glm::length(c - b);
    const double reach = std::clamp(glm::length(targets.positions[target] - a), std::abs(upper - lower) + 1e-9, upper + lower - 1e-9);
    const double cosInterior = std::clamp((upper * upper + lower * lower - reach * reach) / (2.0 * upper * lower), -1.0, 1.0);
    const double wanted = std::clamp(kPi - std::acos(cosInterior), ws.hingeLo[k], ws.hingeHi[k]);
    rotations[d.joint] = glm::normalize(axisAngle(ws.hingeAxisLocal[k], wanted - ws.hingeAngle[k]) * rotations[d.joint]);
    ws.hingeAngle[k] = wanted;
    ws.moved[d.joint] = 1;
  }
  updateMoved();

  const double unit = 1.0 / bodyFactor_;  // work in units of s metres so damping means the same for every body
  const double tolerance = settings_.tolerance;
  double previousSquared = std::numeric_limits<double>::infinity();
  for (report.iterations = 0; report.iterations <= maxIterations; ++report.iterations) {
    double worst = 0.0, squared = 0.0;
    std::array<bool, 3> active{};  // blocks with a target out of tolerance; the others hold still
    for (int t = 0; t < kFullBodyIkTargetCount; ++t) {
      const Vec3 e = (targets.positions[t] - canon(effectors_[t])) * unit;
      ws.error[t] = e;
      const double len = glm::length(e);
      worst = std::max(worst, len);
      squared += len * len;
      if (len > tolerance) active[targetBlock_[t]] = true;
    }
    report.maxError = worst * bodyFactor_;
    if (worst <= tolerance) { report.converged = true; break; }
    if (report.iterations == maxIterations) break;
    if (settings_.stallTolerance > 0.0 && previousSquared - squared < settings_.stallTolerance * previousSquared) {
      report.stalled = true;
      break;
    }
    previousSquared = squared;

    // J'J and J'e straight from the geometry, without forming J: a free joint's three columns for a
    // target at offset r are e_a x r, so a pair of free joints contributes (r_i.r_j) I - r_j r_i' and
    // a hinge with column c = axis x r contributes r_j x c or c_i . c_j. Each target is moved by a few
    // joints only (an arm's target never by the other arm), and only pairs sharing a target are
    // visited (listed in create()). Each block's lower triangle goes row-major into its own stretch of
    // ws.normal's storage, where an L D L' factorisation (J'J + lambda I is symmetric positive
    // definite) solves it in place: at these sizes (4-14 columns) Eigen's dynamic-size LLT costs more
    // than the maths.
    for (std::size_t k = 0; k < dofs_.size(); ++k) {
      const Dof& d = dofs_[k];
      if (!d.hinge || !active[d.block]) continue;
      const int parent = d.parent;
      ws.hingeAxisCanonical[k] = nativeToCanonicalDir(parent >= 0 ? ws.worldRot[parent] * ws.hingeAxisLocal[k] : ws.hingeAxisLocal[k]);
    }
    for (int b = 0; b < blockCount_; ++b) {
      const Block& blk = blocks_[b];
      double* g = ws.gradient.data() + blk.col0;
      std::fill(g, g + blk.cols, 0.0);
      if (active[b] && blk.clearEachIteration)
        std::fill(ws.normal.data() + blockOffset_[b], ws.normal.data() + blockOffset_[b] + blk.cols * blk.cols, 0.0);
    }
    Vec3* r = ws.lever.data();
    Vec3* c = ws.hingeColumn.data();
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      const LeverSlot& sl = slots_[i];
      if (!active[sl.block]) continue;
      const Vec3& e = ws.error[sl.target];
      double* g = ws.gradient.data() + sl.gradientIndex;
      r[i] = (canon(sl.effector) - canon(sl.joint)) * unit;
      if (sl.hinge) {
        c[i] = glm::cross(ws.hingeAxisCanonical[sl.dof], r[i]);
        g[0] += glm::dot(c[i], e);
      } else {
        const Vec3 v = glm::cross(r[i], e);
        g[0] += v.x, g[1] += v.y, g[2] += v.z;
      }
    }
    for (int b = 0; b < blockCount_; ++b) {
      if (!active[b]) continue;
      const int n = blocks_[b].cols;
      double* N = ws.normal.data() + blockOffset_[b];
      // old(x): what a cell holds before this pair adds to it; 0 for the first pair to reach it.
      auto addPairs = [&](int kind, auto&& add) {
        const std::vector<SlotPair>& list = pairs_[b][kind];
        const int first = firstPairs_[b][kind];
        for (int q = 0; q < first; ++q) add(list[q], [](double) { return 0.0; });
        for (int q = first; q < static_cast<int>(list.size()); ++q) add(list[q], [](double x) { return x; });
      };
      addPairs(kFreeFree, [&](const SlotPair& p, auto old) {
        const Vec3 ri = r[p.i], rj = r[p.j];
        const double dot = glm::dot(ri, rj);
        for (int a = 0; a < 3; ++a) {
          double* row = N + p.offset + a * n;
          row[0] = old(row[0]) - rj[a] * ri.x, row[1] = old(row[1]) - rj[a] * ri.y, row[2] = old(row[2]) - rj[a] * ri.z;
          row[a] += dot;
        }
      });
      addPairs(kFreeHinge, [&](const SlotPair& p, auto old) {
        const Vec3 v = glm::cross(r[p.i], c[p.j]);
        double* cell = N + p.offset;
        cell[0] = old(cell[0]) + v.x, cell[p.stride] = old(cell[p.stride]) + v.y, cell[2 * p.stride] = old(cell[2 * p.stride]) + v.z;
      });
      addPairs(kHingeHinge, [&](const SlotPair& p, auto old) { N[p.offset] = old(N[p.offset]) + glm::dot(c[p.i], c[p.j]); });
    }
    for (int b = 0; b < blockCount_; ++b) {
      if (!active[b]) continue;
      const Block& blk = blocks_[b];
      const int n = blk.cols;
      double* N = ws.normal.data() + blockOffset_[b];
      double* g = ws.gradient.data() + blk.col0;
      for (int i = 0; i < n; ++i) N[i * n + i] += settings_.damping;
      const bool solved = blk.limbs > 0 ? detail::arrowheadSolveInPlace(N, n, blk.limbs, g) : detail::ldltSolveInPlace(N, n, rowStart_.data() + blk.col0, g);
      if (!solved) std::fill(g, g + n, 0.0);  // cannot happen with lambda > 0
    }

    // Step clamp: scale the whole step so no joint turns more than maxStepRadians.
    // Squared turns, one square root: sqrt is monotonic and exact for a square, so the same bits.
    double largestSquared = 0.0;
    for (const Dof& d : dofs_)
      largestSquared = std::max(largestSquared, d.hinge ? ws.gradient[d.column] * ws.gradient[d.column] : ws.gradient.segment<3>(d.column).squaredNorm());
    const double largest = std::sqrt(largestSquared);
    const double scale = largest > settings_.maxStepRadians ? settings_.maxStepRadians / largest : 1.0;

    for (std::size_t k = 0; k < dofs_.size(); ++k) {
      const Dof& d = dofs_[k];
      const int parent = d.parent;
      const Quat parentRot = parent >= 0 ? ws.worldRot[parent] : Quat(1, 0, 0, 0);
      if (d.hinge) {
        const double wanted = ws.hingeAngle[k] + scale * ws.gradient[d.column];
        const double next = std::clamp(wanted, ws.hingeLo[k], ws.hingeHi[k]);
        const double step = next - ws.hingeAngle[k];
        if (step == 0.0) continue;
        ws.hingeAngle[k] = next;
        rotations[d.joint] = quatFromRotationVector(step * ws.hingeAxisLocal[k]) * rotations[d.joint];
      } else {
        const Vec3 w(scale * ws.gradient[d.column], scale * ws.gradient[d.column + 1], scale * ws.gradient[d.column + 2]);
        if (glm::dot(w, w) < 1e-30) continue;
        rotations[d.joint] = quatFromRotationVector(glm::conjugate(parentRot) * canonicalToNativeDir(w)) * rotations[d.joint];
      }
      ws.moved[d.joint] = 1;
    }
    // Forward kinematics again for what moved (a converged leg keeps its positions).
    updateMoved();
  }

  // The steps' quaternions are unit to rounding; renormalise once rather than every iteration.
  for (const Dof& d : dofs_) rotations[d.joint] = glm::normalize(rotations[d.joint]);

  // Hinge limits hold by construction; count measured violations to prove it.
  for (std::size_t k = 0; k < dofs_.size(); ++k) {
    const Dof& d = dofs_[k];
    if (!d.hinge) continue;
    const double angle = detail::flexionAngle(canon(d.limbRoot), canon(d.joint), canon(d.limbEnd));
    if (angle < ws.hingeLo[k] - 1e-6 || angle > ws.hingeHi[k] + 1e-6) ++report.hingeViolations;
  }
  return report;
}

template <HumanoidSkeleton S>
void FullBodyIkSolver<S>::setNeckPitch(std::span<Quat> rotations, const HeadingFrame& heading, double pitch, double weight) const {
  Quat parentWorld(1, 0, 0, 0);  // the product forward kinematics forms, in the same order
  for (int a : neckAncestors_) parentWorld = parentWorld * rotations[a];
  const Vec3 axis = glm::normalize(glm::conjugate(parentWorld) * canonicalToNativeDir(heading.right));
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
