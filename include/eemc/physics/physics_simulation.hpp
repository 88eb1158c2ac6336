#pragma once
// PhysicsSimulation: policy -> EmotionController edit -> stable PD -> Bullet, at 30 Hz control with
// 20 substeps of 1/600 s (docs/physics.md; docs/method.md, Physics). Unlike the original system, the edited pose is
// the PD target, so the simulated body itself moves the way the emotion asks. setTargetPAD() works
// at any step; the controller's synthesis and 0.5 s blend run inside the control loop.
//
// The reference clip is looped: the best-matching pair of frames (a, b) of the clip (poses and
// velocities in the heading frame) bounds the loop, phase = (t mod (b - a)) / (b - a), and at every
// wrap the root's horizontal displacement and heading are carried forward, so the character keeps
// walking for as long as it is simulated.
#include <chrono>
#include <cmath>
#include <concepts>
#include <memory>
#include <optional>
#include <vector>

#include <eemc/analysis/feature_context.hpp>
#include <eemc/analysis/pad_estimate.hpp>
#include <eemc/bvh/bvh.hpp>
#include <eemc/core/right_handed_view.hpp>
#include <eemc/emotion_controller.hpp>
#include <eemc/offline/clip_classification.hpp>
#include <eemc/offline/lma_clip_features.hpp>
#include <eemc/offline/motion_quality.hpp>
#include <eemc/physics/motion_policy.hpp>
#include <eemc/physics/physics_humanoid.hpp>

namespace eemc::physics {

// A clip played in a loop with the root carried forward. S: any rig with SkeletonTraits; poses are the rig's.
template <HumanoidSkeleton S>
class LoopedReference {
 public:
  // `poses`: the clip's frames, `frameTime` seconds apart. `skeleton` must outlive the reference.
  static Result<LoopedReference> create(const S& skeleton, std::vector<Pose> poses, double frameTime) {
    if (poses.size() < 2 || !(frameTime > 0) || !std::isfinite(frameTime))
      return makeError(ErrorCode::kInvalidArgument, "physics: the reference clip needs at least 2 frames and a frame time > 0");
    if (auto st = validateSkeleton(skeleton); !st) return makeError(st.error().code, "physics: " + st.error().message);
    for (std::size_t f = 0; f < poses.size(); ++f)
      if (auto st = validatePose(skeleton, poses[f].translations, poses[f].rotations); !st)
        return makeError(st.error().code, "physics: reference frame " + std::to_string(f) + ": " + st.error().message);
    LoopedReference r(skeleton);
    r.frameTime_ = frameTime;
    r.frames_ = std::move(poses);
    r.findLoop();
    return r;
  }
  static Result<LoopedReference> create(const S&& skeleton, std::vector<Pose> poses, double frameTime) = delete;
  // A BVH clip's frames on its skeleton (which must outlive the reference).
  static Result<LoopedReference> create(const BvhClip& clip) requires std::same_as<S, Skeleton> {
    if (clip.frameCount < 2) return makeError(ErrorCode::kInvalidArgument, "physics: the reference clip needs at least 2 frames");
    return create(clip.skeleton, clip.poses(), clip.frameTime);
  }

  int loopStartFrame() const { return a_; }
  int loopEndFrame() const { return b_; }
  double loopDuration() const { return (b_ - a_) * frameTime_; }
  double phase(double t) const {
    const double D = loopDuration();
    const double x = std::fmod(t, D) / D;
    return x < 0 ? x + 1 : x;
  }
  const std::vector<Pose>& clipPoses() const { return frames_; }
  double frameTime() const { return frameTime_; }

  // The reference pose at simulated time t >= 0. `out` must have the joint count (no allocation).
  void sample(double t, Pose& out) const {
    const double D = loopDuration();
    const long k = static_cast<long>(std::floor(t / D));
    double u = (t - k * D) / frameTime_ + a_;
    int f0 = static_cast<int>(std::floor(u));
    double alpha = u - f0;
    if (f0 < a_) {
      f0 = a_;
      alpha = 0;
    }  // t - k D can round to just below 0
    if (f0 >= b_) {
      f0 = b_;
      alpha = 0;
    }
    const int f1 = std::min(f0 + 1, b_);
    const Pose& A = frames_[f0];
    const Pose& B = frames_[f1];
    for (int j = 0; j < A.jointCount(); ++j) {
      out.translations[j] = A.translations[j] + alpha * (B.translations[j] - A.translations[j]);
      out.rotations[j] = alpha == 0 ? A.rotations[j] : glm::normalize(glm::slerp(A.rotations[j], B.rotations[j], alpha));
    }
    // Carry: apply the wrap transform k times (yaw about up, then a horizontal shift; canonical frame).
    Quat yaw(1, 0, 0, 0);
    Vec3 shift(0.0);
    for (long i = 0; i < k; ++i) {  // T_{i+1} = T_i o Delta
      shift = shift + yaw * deltaShift_;
      yaw = glm::normalize(yaw * deltaYaw_);
    }
    if (k > 0) {
      // In the right-handed working frame: a left-handed rig's pose is mirrored there and back.
      work_.convertPose(out, out);
      const Quat rc = frame_.rotationToCanonical();
      const Vec3 p = frame_.toCanonical(out.translations[0]);
      out.translations[0] = frame_.fromCanonical(yaw * p + shift);
      out.rotations[0] = glm::normalize(glm::conjugate(rc) * yaw * rc * out.rotations[0]);
      work_.convertPose(out, out);
    }
  }

 private:
  explicit LoopedReference(const S& skeleton) : work_(skeleton), frame_(canonicalFrameOf(skeleton)) {}

  // The role positions of frame f (canonical frame). `scratch` has the joint count.
  void rolesOf(int f, Pose& scratch, std::vector<Vec3>& wp, std::vector<Quat>& wr, PerRole<Vec3>& roles) const {
    work_.convertPose(frames_[static_cast<std::size_t>(f)], scratch);
    forwardKinematics(work_.view(), scratch, wp, wr);
    canonicalRolePositions(work_.view(), wp, roles);
  }

  // Heading-frame descriptor of frame f: role positions relative to the pelvis and their velocities.
  std::vector<double> descriptor(int f, Pose& scratch, std::vector<Vec3>& wp, std::vector<Quat>& wr) const {
    PerRole<Vec3> r0{}, r1{};
    const int g = std::min(f + 1, static_cast<int>(frames_.size()) - 1), h = g == f ? f - 1 : f;
    rolesOf(h, scratch, wp, wr, r0);
    rolesOf(g, scratch, wp, wr, r1);
    HeadingFrame hf;
    computeHeadingFrame(r0[index(Role::kPelvis)], r0[index(Role::kLeftHip)], r0[index(Role::kRightHip)], hf);
    std::vector<double> d;
    const double dt = (g - h) * frameTime_;
    for (std::size_t r = 0; r < kRoleCount; ++r) {
      const Vec3 p = hf.toLocal(r0[r]);
      const Vec3 vw = (r1[r] - r0[r]) / dt;
      const Vec3 vl(glm::dot(vw, hf.right), glm::dot(vw, hf.up), glm::dot(vw, hf.forward));
      for (int k = 0; k < 3; ++k) {
        d.push_back(p[k]);
        d.push_back(0.1 * vl[k]);
      }
    }
    return d;
  }

  void findLoop() {
    const int n = static_cast<int>(frames_.size());
    const int joints = frames_[0].jointCount();
    Pose scratch(joints);
    std::vector<Vec3> wp(static_cast<std::size_t>(joints));
    std::vector<Quat> wr(static_cast<std::size_t>(joints));
    std::vector<std::vector<double>> d(n);
    for (int f = 0; f < n; ++f) d[f] = descriptor(f, scratch, wp, wr);
    const int minLen = std::max(1, std::min(n - 1, std::max(static_cast<int>(std::lround(0.8 / frameTime_)), (n - 1) / 2)));
    double best = 1e300;
    a_ = 0;
    b_ = n - 1;
    for (int a = 0; a + minLen < n; ++a)
      for (int b = a + minLen; b < n; ++b) {
        double e = 0;
        for (std::size_t k = 0; k < d[a].size(); ++k) e += (d[a][k] - d[b][k]) * (d[a][k] - d[b][k]);
        e -= 1e-6 * (b - a);  // prefer longer loops on ties
        if (e < best) {
          best = e;
          a_ = a;
          b_ = b;
        }
      }
    // Wrap transform Delta: maps frame a onto frame b (yaw about up + horizontal shift).
    PerRole<Vec3> ra{}, rb{};
    rolesOf(a_, scratch, wp, wr, ra);
    rolesOf(b_, scratch, wp, wr, rb);
    HeadingFrame ha, hb;
    computeHeadingFrame(ra[index(Role::kPelvis)], ra[index(Role::kLeftHip)], ra[index(Role::kRightHip)], ha);
    computeHeadingFrame(rb[index(Role::kPelvis)], rb[index(Role::kLeftHip)], rb[index(Role::kRightHip)], hb);
    const double psi = std::atan2(hb.forward.x, hb.forward.z) - std::atan2(ha.forward.x, ha.forward.z);
    deltaYaw_ = axisAngle(Vec3(0, 1, 0), psi);
    // The root (joint 0) is what gets transformed: p' = yaw p + shift, chosen so that the pelvis of
    // frame a lands horizontally on the pelvis of frame b.
    const Vec3 pa = ra[index(Role::kPelvis)], pb = rb[index(Role::kPelvis)];
    Vec3 s = pb - deltaYaw_ * pa;
    s.y = 0;
    deltaShift_ = s;
  }

  RightHandedRig<S> work_;
  CanonicalFrame frame_;
  double frameTime_ = 1.0 / 30.0;
  std::vector<Pose> frames_;
  int a_ = 0, b_ = 1;
  Quat deltaYaw_{1, 0, 0, 0};
  Vec3 deltaShift_{0.0};
};

struct PhysicsRunSettings {
  double seconds = 10.0;
  PhysicsSettings physics;
  ControllerSettings controller;
};

struct PhysicsStats {
  bool fell = false;
  double fellTime = -1.0;          // s, first time the fall criterion held
  std::string fellReason;          // what the fall test (kFallTrunkTiltDeg) saw first: pelvis low, non-foot contact or trunk tilted
  double trackingErrorDeg = 0;     // mean joint angle error against the (edited) PD target, actuated joints
  double trackingErrorMaxDeg = 0;  // largest per-step mean
  double residualForceMean = 0, residualForceMax = 0;    // N
  double residualTorqueMean = 0, residualTorqueMax = 0;  // N m
  double residualVerticalMean = 0;                       // N, mean of the vertical (up) force component: body weight carried
  double residualHorizontalMean = 0;                     // N, mean horizontal force magnitude
  double minPelvisHeight = 1e9;                          // m above the ground
  long substeps = 0, controlSteps = 0;
};

// S: any rig with SkeletonTraits (poses in and out are the rig's); a BVH clip's Skeleton has a
// create() of its own and gives its motion back as clips.
template <HumanoidSkeleton S>
class PhysicsSimulation {
 public:
  // The fall test: the pelvis below half its standing height, a non-foot link on the ground, or the
  // trunk (pelvis to neck) turned this far from the target's.
  static constexpr double kFallTrunkTiltDeg = 45.0;

  // `reference`: the motion to track, `frameTime` seconds apart; `skeleton` must outlive the simulation.
  // `policy` defaults to reference tracking.
  static Result<std::unique_ptr<PhysicsSimulation>> create(const S& skeleton, std::vector<Pose> reference, double frameTime,
                                                           std::shared_ptr<const ModelBundle> models, const PhysicsRunSettings& settings = {},
                                                           std::unique_ptr<MotionPolicy<S>> policy = nullptr) {
    return createOn(skeleton, nullptr, std::move(reference), frameTime, std::move(models), settings, std::move(policy));
  }
  static Result<std::unique_ptr<PhysicsSimulation>> create(const S&& skeleton, std::vector<Pose> reference, double frameTime,
                                                           std::shared_ptr<const ModelBundle> models, const PhysicsRunSettings& settings = {},
                                                           std::unique_ptr<MotionPolicy<S>> policy = nullptr) = delete;
  // A BVH clip, copied: the simulation owns its skeleton.
  static Result<std::unique_ptr<PhysicsSimulation>> create(const BvhClip& clip, std::shared_ptr<const ModelBundle> models,
                                                           const PhysicsRunSettings& settings = {},
                                                           std::unique_ptr<MotionPolicy<S>> policy = nullptr) requires std::same_as<S, Skeleton> {
    if (clip.frameCount < 2) return makeError(ErrorCode::kInvalidArgument, "physics: the reference clip needs at least 2 frames");
    auto owned = std::make_unique<const BvhClip>(clip);
    const Skeleton& skeleton = owned->skeleton;
    return createOn(skeleton, std::move(owned), clip.poses(), clip.frameTime, std::move(models), settings, std::move(policy));
  }

 private:
  static Result<std::unique_ptr<PhysicsSimulation>> createOn(const S& skeleton, std::unique_ptr<const BvhClip> clip, std::vector<Pose> reference,
                                                             double frameTime, std::shared_ptr<const ModelBundle> models,
                                                             const PhysicsRunSettings& settings, std::unique_ptr<MotionPolicy<S>> policy) {
    // At least one recorded frame of the output clip, at most an hour.
    const double shortest = 1.0 / settings.physics.controlHz;
    if (!(settings.seconds >= shortest && settings.seconds <= 3600.0))
      return makeError(ErrorCode::kInvalidArgument,
                       "physics: seconds must be in [" + std::to_string(shortest) + ", 3600], got " + std::to_string(settings.seconds));
    auto ref = LoopedReference<S>::create(skeleton, std::move(reference), frameTime);
    if (!ref) return ref.error();
    std::unique_ptr<PhysicsSimulation> s(new PhysicsSimulation(skeleton, std::move(clip), std::move(ref).value(), settings));
    auto h = PhysicsHumanoid<S>::create(skeleton, s->reference_.clipPoses(), settings.physics);
    if (!h) return h.error();
    s->humanoid_ = std::move(h).value();
    // The controller records the baseline of one loop for its coefficient fit.
    ControllerSettings cs = settings.controller;
    const int loopKeyframes = static_cast<int>(s->reference_.loopDuration() * 6.0);
    cs.synthesis.baselineCapacity = std::max(cs.synthesis.baselineCapacity, loopKeyframes + 2);
    cs.synthesis.minBaselineKeyframes = std::max(1, std::min(cs.synthesis.minBaselineKeyframes, loopKeyframes));
    auto ctl = EmotionController<S>::create(skeleton, std::move(models), cs);
    if (!ctl) return ctl.error();
    s->controller_ = std::make_unique<EmotionController<S>>(std::move(ctl).value());
    s->policy_ = policy ? std::move(policy) : std::make_unique<ReferenceTrackingPolicy<S>>();
    return s;
  }

 public:
  // Offline edit: records the baseline over one loop of the reference, finishes synthesis toward
  // `target` and starts the simulation with the edit fully applied. Call before the first step().
  Status prepareEdit(const Pad& target) {
    if (started_) return makeError(ErrorCode::kInvalidArgument, "physics: prepareEdit must come before the first step");
    if (auto st = recordBaseline(); !st) return st;
    if (auto st = controller_->setTargetPAD(target); !st) return st;
    if (auto st = controller_->finishSynthesis(); !st) return st;
    controller_->completeTransition();
    controller_->resetStream();
    return {};
  }
  // Same warm-up without an edit (the unedited run sees the identical controller history).
  Status prepareBaseline() {
    if (started_) return makeError(ErrorCode::kInvalidArgument, "physics: prepareBaseline must come before the first step");
    if (auto st = recordBaseline(); !st) return st;
    controller_->resetStream();
    return {};
  }

  // Live: a new target at any step (synthesis runs over the next control steps, then blends in).
  Status setTargetPAD(const Pad& pad) { return controller_->setTargetPAD(pad); }
  void clearTarget() { controller_->clearTarget(); }

  // One control step (1/30 s): policy -> edit -> PD targets -> substeps. The first call also puts
  // the body into the first target pose.
  Status step() {
    const double dtc = humanoid_->controlDt();
    const double t = steps_ * dtc;
    if (!started_) {
      if (auto st = computeTarget(t); !st) return st;
      // Velocities of the start state: the same edit one step later, on a copy of the controller.
      EmotionController<S> probe = *controller_;
      reference_.sample(t + dtc, ref_);
      PolicyContext<S> pc{*humanoid_, t + dtc, reference_.phase(t + dtc), ref_};
      if (auto st = policy_->act(pc, policyTarget_); !st) return st;
      if (auto st = probe.update(policyTarget_, dtc, nextTarget_); !st) return st;
      humanoid_->resetToPose(edited_, nextTarget_, dtc);
      humanoid_->setTargets(targets_);
      started_ = true;
      record();
    } else {
      if (auto st = computeTarget(t); !st) return st;
      humanoid_->setTargets(targets_);
    }
    double stepForce = 0;
    for (int i = 0; i < humanoid_->settings().substeps; ++i) {
      const SubstepReport r = humanoid_->substep();
      ++stats_.substeps;
      stepForce += r.residualForce;
      forceSum_ += r.residualForce;
      torqueSum_ += r.residualTorque;
      verticalSum_ += r.force.y;
      horizontalSum_ += std::hypot(r.force.x, r.force.z);
      stats_.residualForceMax = std::max(stats_.residualForceMax, r.residualForce);
      stats_.residualTorqueMax = std::max(stats_.residualTorqueMax, r.residualTorque);
      const double ph = humanoid_->pelvisHeight();
      stats_.minPelvisHeight = std::min(stats_.minPelvisHeight, ph);
      if (!stats_.fell && (r.nonFootContact || ph < 0.5 * humanoid_->standingPelvisHeight())) {
        stats_.fell = true;
        stats_.fellTime = t + (i + 1) * humanoid_->substepDt();
        stats_.fellReason = r.nonFootContact ? "non-foot contact" : "pelvis below 50 % of its standing height";
      }
    }
    lastStepForce_ = stepForce / humanoid_->settings().substeps;
    ++steps_;
    ++stats_.controlSteps;
    // Tracking error against this step's target.
    humanoid_->simulatedFrames(simFrames_);
    double err = 0;
    int joints = 0;
    for (std::size_t l : kActionLinks) {
      const Quat rel = glm::conjugate(simFrames_.rot[kLinkParents[l]]) * simFrames_.rot[l];
      err += radToDeg(detail::rotationAngle(rel, targets_.relative[l]));
      ++joints;
    }
    err /= joints;
    errSum_ += err;
    // A body that goes on walking bent far over has fallen too (the pelvis may stay high).
    const Vec3 trunk = simFrames_.pos[2] - simFrames_.pos[0], wanted = targetFrames_.pos[2] - targetFrames_.pos[0];
    const double tilt = std::acos(std::clamp(glm::dot(glm::normalize(trunk), glm::normalize(wanted)), -1.0, 1.0));
    if (!stats_.fell && tilt > degToRad(kFallTrunkTiltDeg)) {
      stats_.fell = true;
      stats_.fellTime = t + dtc;
      stats_.fellReason = "trunk tilted more than 45 deg from the target's";
    }
    stats_.trackingErrorMaxDeg = std::max(stats_.trackingErrorMaxDeg, err);
    record();
    return {};
  }

  double time() const { return steps_ * humanoid_->controlDt(); }
  long steps() const { return steps_; }
  PhysicsStats stats() const {
    PhysicsStats s = stats_;
    s.trackingErrorDeg = steps_ > 0 ? errSum_ / double(steps_) : 0.0;
    s.residualForceMean = s.substeps ? forceSum_ / double(s.substeps) : 0.0;
    s.residualTorqueMean = s.substeps ? torqueSum_ / double(s.substeps) : 0.0;
    s.residualVerticalMean = s.substeps ? verticalSum_ / double(s.substeps) : 0.0;
    s.residualHorizontalMean = s.substeps ? horizontalSum_ / double(s.substeps) : 0.0;
    return s;
  }
  // The recorded simulated motion: one pose per control step plus the start state.
  const std::vector<Pose>& simulatedPoses() const { return recorded_; }
  const std::vector<Pose>& targetPoses() const { return recordedTargets_; }
  const Pose& targetPose() const { return edited_; }
  // The simulated body's pose after the last step (or the start state), on the skeleton.
  const Pose& simulatedPose() const { return sim_; }
  // Mean residual root force magnitude over the last control step's substeps (N).
  double lastResidualForce() const { return lastStepForce_; }
  // Whether step() appends to simulatedPoses()/targetPoses() (default on). An interactive run that
  // goes on indefinitely turns it off so memory stays bounded; simulatedPose() is kept either way.
  void setRecording(bool on) { recording_ = on; }
  const PhysicsHumanoid<S>& humanoid() const { return *humanoid_; }
  PhysicsHumanoid<S>& humanoid() { return *humanoid_; }
  EmotionController<S>& controller() { return *controller_; }
  const LoopedReference<S>& reference() const { return reference_; }
  MotionPolicy<S>& policy() { return *policy_; }
  const S& skeleton() const { return *skeleton_; }
  // Reserves room for `seconds` of recorded motion (so steps do not reallocate).
  void reserve(double seconds) {
    const std::size_t n = static_cast<std::size_t>(std::ceil(seconds * humanoid_->settings().controlHz)) + 2;
    recorded_.reserve(n);
    recordedTargets_.reserve(n);
  }

  // The recorded motion as a clip with the skeleton's hierarchy and channels (and the input clip's file
  // units when made from one), one frame per control step.
  BvhClip simulatedClip() const requires std::same_as<S, Skeleton> { return toClip(recorded_); }
  BvhClip targetClip() const requires std::same_as<S, Skeleton> { return toClip(recordedTargets_); }

 private:
  PhysicsSimulation(const S& skeleton, std::unique_ptr<const BvhClip> clip, LoopedReference<S> reference, const PhysicsRunSettings& settings)
      : skeleton_(&skeleton), clip_(std::move(clip)), settings_(settings), reference_(std::move(reference)) {
    const int n = SkeletonTraits<S>::jointCount(skeleton);
    ref_ = Pose(n);
    policyTarget_ = Pose(n);
    edited_ = Pose(n);
    nextTarget_ = Pose(n);
    sim_ = Pose(n);
  }

  Status recordBaseline() {
    const double dtc = 1.0 / settings_.physics.controlHz;
    const int n = static_cast<int>(std::ceil(reference_.loopDuration() / dtc));
    for (int i = 0; i <= n; ++i) {
      reference_.sample(i * dtc, ref_);
      if (auto st = controller_->update(ref_, dtc, edited_); !st) return st;
    }
    return {};
  }

  Status computeTarget(double t) {
    reference_.sample(t, ref_);
    PolicyContext<S> pc{*humanoid_, t, reference_.phase(t), ref_};
    if (auto st = policy_->act(pc, policyTarget_); !st) return st;
    if (auto st = controller_->update(policyTarget_, humanoid_->controlDt(), edited_); !st) return st;
    humanoid_->roleFrames(edited_, targetFrames_);  // kept for the fall test after the substeps
    humanoid_->targetsFromFrames(targetFrames_, targets_);
    return {};
  }

  void record() {
    humanoid_->simulatedPose(edited_, sim_);
    if (!recording_) return;
    recorded_.push_back(sim_);
    recordedTargets_.push_back(edited_);
  }

  BvhClip toClip(const std::vector<Pose>& poses) const requires std::same_as<S, Skeleton> {
    BvhClip out;
    if (clip_) {
      out.skeleton = clip_->skeleton;
      out.metresPerFileUnit = clip_->metresPerFileUnit;
    } else {
      out.skeleton = *skeleton_;
    }
    out.frameCount = static_cast<int>(poses.size());
    out.frameTime = humanoid_->controlDt();
    out.values.assign(static_cast<std::size_t>(out.frameCount) * out.skeleton.channelCount(), 0.0);
    for (int f = 0; f < out.frameCount; ++f) out.setFrameFromPose(f, poses[f]);
    return out;
  }

  const S* skeleton_;
  std::unique_ptr<const BvhClip> clip_;  // the input clip when made from one (it owns the skeleton)
  PhysicsRunSettings settings_;
  LoopedReference<S> reference_;
  std::unique_ptr<PhysicsHumanoid<S>> humanoid_;
  std::unique_ptr<EmotionController<S>> controller_;
  std::unique_ptr<MotionPolicy<S>> policy_;
  Pose ref_, policyTarget_, edited_, nextTarget_, sim_;
  LinkTargets targets_;
  RoleFrames simFrames_, targetFrames_;
  bool started_ = false, recording_ = true;
  long steps_ = 0;
  double lastStepForce_ = 0;
  PhysicsStats stats_;
  double errSum_ = 0, forceSum_ = 0, torqueSum_ = 0, verticalSum_ = 0, horizontalSum_ = 0;
  std::vector<Pose> recorded_, recordedTargets_;
};

struct PhysicsRunResult {
  BvhClip motion;  // simulated, same hierarchy as the input, 1/30 s frames
  PhysicsStats stats;
  Pad simulatedPad;           // classifier's clip-final PAD of the simulated motion
  Pad targetPad;              // ... of the kinematic target stream (the edit the PD tracked)
  std::optional<Pad> target;  // requested emotion, if any
  int loopStart = 0, loopEnd = 0;
  double wallSeconds = 0, realTimeFactor = 0;  // control loop only (setup excluded)
  double bodyWeight = 0;                       // N, M g of the simulated body
  // The feet (motion_quality.hpp), of the simulated motion and of the kinematic target stream it
  // tracked, up to a fall: mean horizontal ankle speed in ground contact (m/s) and how high the ankles
  // lift (m).
  double footSlide = 0, footSlideTarget = 0;
  double footClearance = 0, footClearanceTarget = 0;
};

// Offline: simulate `settings.seconds` of the clip, edited toward `target` when given.
inline Result<PhysicsRunResult> simulateClip(const BvhClip& clip, std::shared_ptr<const ModelBundle> models, std::optional<Pad> target,
                                             const PhysicsRunSettings& settings = {}, std::unique_ptr<MotionPolicy<Skeleton>> policy = nullptr) {
  if (target && !isValidPad(*target)) return makeError(ErrorCode::kInvalidArgument, "physics: every PAD axis must be a finite number in [-1, 1]");
  const ModelBundle& bundle = *models;
  auto sim = PhysicsSimulation<Skeleton>::create(clip, models, settings, std::move(policy));
  if (!sim) return sim.error();
  PhysicsSimulation<Skeleton>& s = **sim;
  if (auto st = target ? s.prepareEdit(*target) : s.prepareBaseline(); !st) return st.error();
  s.reserve(settings.seconds);
  const long steps = std::lround(settings.seconds * settings.physics.controlHz);
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < steps; ++i)
    if (auto st = s.step(); !st) return Error{st.error().code, "physics step " + std::to_string(i) + ": " + st.error().message};
  PhysicsRunResult r;
  r.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.realTimeFactor = r.wallSeconds > 0 ? settings.seconds / r.wallSeconds : 0;
  r.stats = s.stats();
  r.motion = s.simulatedClip();
  r.target = target;
  r.loopStart = s.reference().loopStartFrame();
  r.loopEnd = s.reference().loopEndFrame();
  r.bodyWeight = s.humanoid().totalMass() * kGravity;
  const BvhClip targets = s.targetClip();
  auto pad = classifyClipFinal(r.motion, bundle);
  if (!pad) return pad.error();
  r.simulatedPad = *pad;
  auto tpad = classifyClipFinal(targets, bundle);
  if (!tpad) return tpad.error();
  r.targetPad = *tpad;
  auto simTrack = roleTrackOf(r.motion);
  if (!simTrack) return simTrack.error();
  auto targetTrack = roleTrackOf(targets);
  if (!targetTrack) return targetTrack.error();
  if (r.stats.fell) {  // the feet of a body on the ground say nothing about its walk
    const auto upright = static_cast<std::size_t>(std::max(2.0, std::floor(r.stats.fellTime * settings.physics.controlHz)));
    if (simTrack->frames.size() > upright) simTrack->frames.resize(upright);
    if (targetTrack->frames.size() > upright) targetTrack->frames.resize(upright);
  }
  r.footSlide = footSkating(*simTrack);
  r.footSlideTarget = footSkating(*targetTrack);
  r.footClearance = footClearance(*simTrack);
  r.footClearanceTarget = footClearance(*targetTrack);
  return r;
}

}  // namespace eemc::physics
