#pragma once
// The edit's inverse kinematics: each part of the body solved where the problem is well posed, in
// this order every frame:
//   1. pelvis: moved to its target (the legs are re-solved below, so the feet stay where they were),
//      but never raised beyond what the legs can reach;
//   2. spine: the joints between pelvis and neck turned (JacobianIkSolver: least turn from the input,
//      warm-started from the previous frame) until the neck meets its target;
//   3. neck pitch set directly;
//   4. legs: analytic two-bone solves from the hips to the ankle targets, the knee bending toward the
//      input's own knee (so no rig bends a knee backwards), each foot keeping its input world orientation;
//   5. hands: wrist targets inside the torso or a thigh moved out to the surface (body_keep_out.hpp);
//   6. arms: analytic two-bone solves from the shoulders (where the spine put them) to the wrist
//      targets, the elbow bending toward its target; the upper arm takes the smallest swing from the
//      input (its twist is kept) and the hand its input orientation relative to the forearm;
//   7. continuity: no joint turns from one frame to the next by more than the input's own turn plus a
//      margin (a safety net: the solves above are continuous in their targets).
// Built once per skeleton (immutable, shareable); per character a BodyIkContext holds the history
// (warm start, last frame) and scratch memory. solve() never allocates.
#include <array>
#include <span>
#include <vector>

#include <eemc/core/heading_frame.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/core/result.hpp>
#include <eemc/core/skeleton_traits.hpp>
#include <eemc/ik/body_keep_out.hpp>
#include <eemc/ik/jacobian_ik_solver.hpp>
#include <eemc/ik/two_bone_ik.hpp>

namespace eemc {

struct BodyIkSettings {
  // Arms soften their reach over the last 5 % of extension, legs over the last 2 % (planted feet must
  // be met); neither below the limb's own extension, so a target the input already meets stays exact.
  TwoBoneIkSettings arms;
  TwoBoneIkSettings legs = [] {
    TwoBoneIkSettings s;
    s.softReach = 0.02;
    return s;
  }();
  JacobianIkSettings spine;
  // Keep-out radii as fractions of the body scale L; 0 turns a volume off.
  double torsoKeepOut = kTorsoKeepOutRadius;
  double thighKeepOut = kThighKeepOutRadius;
  // Continuity: the extra turn per second a joint may make beyond the input's own (0: no limit). The
  // default allows 4 degrees per frame at 30 Hz beyond the input's change.
  double maxExtraTurnSpeed = degToRad(240.0);
  // Every field, for the identity of a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.arms, s.legs, s.spine, s.torsoKeepOut, s.thighKeepOut, s.maxExtraTurnSpeed);
  }
};

// Targets in the canonical frame (Y up, metres), world space. Index 0 is the left side, 1 the right.
struct BodyIkTargets {
  Vec3 pelvis{0.0};
  Vec3 neck{0.0};
  std::array<Vec3, 2> wrist{}, elbow{}, ankle{};
  double neckPitch = 0.0;        // radians about the heading frame's lateral axis, relative to the rest pose; positive looks up
  double neckPitchWeight = 0.0;  // 0 leaves the neck's own pitch, 1 sets neckPitch, between blends
  // How much of the edit these targets are (0: the input's own positions): the arms' solves blend with
  // the input by it, so an edit fading in starts exactly from the input.
  double weight = 1.0;
  // World positions (skeleton units and axes, one per joint) of the pose as captured, when the solve's
  // input was already changed (by the expression layer): the hands may then come as close to the body
  // as they did in the capture, not as the changed pose put them, and a hand the continuity limit holds
  // inside is left there rather than pulled out at once. Empty: the input is the capture.
  std::span<const Vec3> captured;
};

struct BodyIkReport {
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.spineIterations, s.spineConverged, s.maxError, s.unreachable, s.maxShortfall, s.keptOut, s.rateLimited, s.keptOverContinuity,
      s.hingeViolations);
  }
  int spineIterations = 0;
  bool spineConverged = true;
  double maxError = 0.0;       // metres: largest miss of a target that was within reach (expected ~0)
  int unreachable = 0;         // targets out of reach this frame (neck, wrists, ankles, a limited pelvis raise)
  double maxShortfall = 0.0;   // metres: how far the farthest of those was out of reach
  int keptOut = 0;             // wrist targets moved out of the body
  int rateLimited = 0;         // joints whose turn the continuity limit cut this frame
  int keptOverContinuity = 0;  // arms solved again without the limit because it held a hand inside the body
  int hingeViolations = 0;     // knees or elbows bent backwards or past their limit after the solve (expected 0)
};

template <HumanoidSkeleton S>
class BodyIkSolver;

// One character's history and scratch memory. prepare() sizes it for a solver; reset() forgets the
// history (the next solve starts cold and unlimited, e.g. when a clip loops).
class BodyIkContext {
 public:
  template <HumanoidSkeleton S>
  void prepare(const BodyIkSolver<S>& solver) {
    const auto n = static_cast<std::size_t>(solver.jointCount());
    worldPos.assign(n, Vec3(0.0));
    worldRot.assign(n, Quat(1, 0, 0, 0));
    input.assign(n, Quat(1, 0, 0, 0));
    previousInput.assign(n, Quat(1, 0, 0, 0));
    previousOutput.assign(n, Quat(1, 0, 0, 0));
    spineChange.assign(solver.spine().chain().size(), Vec3(0.0));
    hasHistory = false;
    hingeKnown.fill(false);
    hingeTrust.fill(0.0);
    kneesSeen = false;
  }
  void reset() {
    std::fill(spineChange.begin(), spineChange.end(), Vec3(0.0));
    hasHistory = false;
    pelvisDrop = 0.0;
  }
  // A frame shown without solving (no edit): the next solve's continuity limit starts from it.
  void recordUnsolved(std::span<const Quat> rotations) {
    if (previousInput.size() != rotations.size()) return;
    std::copy(rotations.begin(), rotations.end(), previousInput.begin());
    std::copy(rotations.begin(), rotations.end(), previousOutput.begin());
    std::fill(spineChange.begin(), spineChange.end(), Vec3(0.0));
    hasHistory = true;
    pelvisDrop = 0.0;
  }
  // What changes after construction, for a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.spineIterationLimit, s.worldPos, s.worldRot, s.inputKinematicsReady, s.input, s.previousInput, s.previousOutput, s.spineChange);
    a(s.hasHistory, s.hingeLocal, s.hingeKnown, s.hingeTrust, s.pelvisDrop, s.kneeMean, s.kneeSwing, s.kneesSeen);
  }
  bool fits(std::size_t joints, std::size_t spineJoints) const { return worldPos.size() == joints && spineChange.size() == spineJoints; }

  // This character's cap on the spine solver's iterations, below the shared solver's own
  // (BodyIkSettings::spine.maxIterations); 0: none. Kept by prepare() and reset().
  int spineIterationLimit = 0;

  std::vector<Vec3> worldPos;  // native, this frame
  std::vector<Quat> worldRot;  // native, this frame
  // Set by a caller that has just written the input pose's forward kinematics (native) into worldPos
  // and worldRot itself: the next solve then uses them instead of computing them again (and clears it).
  bool inputKinematicsReady = false;
  std::vector<Quat> input, previousInput, previousOutput;  // local rotations
  std::vector<Vec3> spineChange;                           // the spine's solution, warm start for the next frame
  bool hasHistory = false;
  // Per limb (left arm, right arm, left leg, right leg): the middle joint's hinge axis as the input last
  // showed it bent, in the upper segment's frame (native), for frames where the input limb is straight.
  std::array<Vec3, 4> hingeLocal{};
  std::array<bool, 4> hingeKnown{};
  std::array<double, 4> hingeTrust{};  // grows from 0 to 1 over a third of a second once the axis is known
  double pelvisDrop = 0.0;             // metres the pelvis is below its target so the legs reach their ankle targets
  // Where the knees are on average lately (heading frame, from the pelvis) and how far they swing about
  // that: the region the thighs sweep, which hand targets are kept out of before the thighs themselves.
  std::array<Vec3, 2> kneeMean{};
  std::array<double, 2> kneeSwing{};
  bool kneesSeen = false;
};

template <HumanoidSkeleton S>
class BodyIkSolver {
 public:
  static Result<BodyIkSolver> create(const S& skeleton, BodyIkSettings settings = {});

  int jointCount() const { return jointCount_; }
  double bodyScale() const { return bodyScale_; }
  // s = L / 0.8314, the factor the posture rules' constants scale by.
  double bodyFactor() const { return bodyScale_ / kReferenceBodyScale; }
  const BodyIkSettings& settings() const { return settings_; }
  const JacobianIkSolver<S>& spine() const { return spine_; }

  // translations/rotations: the pose to edit (local, native) on entry, the edited pose on exit.
  // heading: the input's heading frame; dt: seconds since the previous solve with this context (0 starts
  // afresh: no continuity limit, cold spine start).
  BodyIkReport solve(std::span<Vec3> translations, std::span<Quat> rotations, const BodyIkTargets& targets, const HeadingFrame& heading, double dt,
                     BodyIkContext& context) const;

 private:
  struct Limb {
    int start = -1, mid = -1, end = -1;
    int toe = -1;           // legs: a child of the ankle whose direction hints where the knee points (-1: none)
    std::vector<int> path;  // start to end, every joint on the way
  };
  // What one solve carries between its steps.
  struct Pass {
    Pass(std::span<Vec3> t, std::span<Quat> r, const BodyIkTargets& goal, const HeadingFrame& h, double step, BodyIkContext& c, BodyIkReport& out)
        : translations(t), rotations(r), targets(goal), heading(h), dt(step), ctx(c), report(out) {}
    std::span<Vec3> translations;
    std::span<Quat> rotations;
    const BodyIkTargets& targets;
    const HeadingFrame& heading;
    double dt;
    BodyIkContext& ctx;
    BodyIkReport& report;
    std::array<Quat, 2> footWorld{};       // the input's, kept
    std::array<double, 2> legExtension{};  // hip to ankle in the input
    KeepOutVolume sweep;                   // the region the thighs sweep
    std::array<std::array<double, 3>, 2>
        wristDepth{};            // per wrist and keep-out volume (torso, thighs, their sweep): the input wrist's distance to its core
    double cosHalfMargin = 1.0;  // continuity: a turn with |dot| at least this is within the margin
    // Where the pelvis went below its target (legs that cannot reach), the neck, elbow and wrist
    // targets go down with it, so the upper body keeps its shape instead of reaching up for them.
    Vec3 carried{0.0};
  };

  void forward(Pass& p) const;
  Vec3 at(const Pass& p, int joint) const { return frame_.toCanonical(p.ctx.worldPos[static_cast<std::size_t>(joint)]); }
  const Quat& parentWorld(const Pass& p, int joint) const {
    return p.ctx.worldRot[static_cast<std::size_t>(parents_[static_cast<std::size_t>(joint)])];
  }
  Quat toNative(const Quat& canonicalDelta) const;
  std::array<KeepOutVolume, 2> bodyVolumes(const Pass& p, const Vec3& leftKnee, const Vec3& rightKnee) const;
  void count(Pass& p, double shortfall, double error) const;
  void readInput(Pass& p) const;
  Vec3 captured(const Pass& p, int joint) const;
  std::array<KeepOutVolume, 2> capturedVolumes(const Pass& p, const Vec3& leftKnee, const Vec3& rightKnee) const;
  void sweepThighs(Pass& p) const;
  void solveTrunk(Pass& p) const;
  std::array<Vec3, 2> solveLegs(Pass& p) const;
  void solveArms(Pass& p, const std::array<Vec3, 2>& knees) const;
  void placePelvis(Pass& p) const;
  void solveSpine(Pass& p) const;
  void setNeckPitch(Pass& p) const;
  Vec3 hingeAxis(Pass& p, int limbIndex, const Limb& limb) const;
  Quat applyLimb(Pass& p, const Limb& limb, const TwoBoneIkResult& r) const;
  void checkFlexion(Pass& p, const TwoBoneIkResult& r, double cosMaxFlexion, const Vec3& a, const Vec3& b, const Vec3& c) const;
  bool limitTurn(Pass& p, int joint) const;
  bool limitLimb(Pass& p, const Limb& limb) const;
  Vec3 solveLeg(Pass& p, int side) const;
  bool solveArm(Pass& p, int side, const std::array<KeepOutVolume, 2>& held, bool limit) const;
  void holdHandOut(Pass& p, int side, const std::array<KeepOutVolume, 2>& held) const;

  BodyIkSettings settings_;
  CanonicalFrame frame_;
  Quat toCanonical_{1, 0, 0, 0};
  int jointCount_ = 0;
  double bodyScale_ = 1.0;
  int pelvis_ = -1, neck_ = -1;
  Quat neckRest_{1, 0, 0, 0};  // the neck's rest rotation (native): its pitch is measured from there
  std::vector<int> parents_;
  std::array<Limb, 2> arms_{}, legs_{};
  JacobianIkSolver<S> spine_;
  double cosArmFold_ = -1.0, cosLegFold_ = -1.0;  // cos(maxFlexion) of arms and legs
};

}  // namespace eemc

#include <eemc/ik/impl/body_ik_solver_impl.hpp>
