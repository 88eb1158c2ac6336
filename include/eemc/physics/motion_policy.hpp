#pragma once
// Motion policies: what decides the target pose of a physics-driven character each control step.
// A policy sees the simulated state and the phase of the reference motion and returns a target pose
// (local rotations + root, skeleton units). The physics simulation then hands that pose to the
// EmotionController, whose edited pose becomes the PD target (physics_simulation.hpp).
//
//  * ReferenceTrackingPolicy: the mocap pose at the current phase.
//  * MlpResidualPolicy: an MLP (our "eemc-mlp" JSON, docs/model-format.md) maps a 197-value
//    observation to 28 joint offsets added to the reference pose, the layout of the original
//    system's policy (docs/method.md, Physics). docs/physics.md gives the exact layout so a policy trained
//    elsewhere can be exported to it. We ship no trained policy.
#include <array>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

#include <eemc/core/heading_frame.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/core/result.hpp>
#include <eemc/io/mlp_json.hpp>
#include <eemc/models/mlp.hpp>
#include <eemc/physics/physics_humanoid.hpp>

namespace eemc::physics {

// S: the rig (PhysicsHumanoid<S>).
template <HumanoidSkeleton S>
struct PolicyContext {
  const PhysicsHumanoid<S>& humanoid;  // the simulated state (read it through linkStates / simulatedFrames)
  double time = 0.0;                   // simulated seconds since the start
  double phase = 0.0;                  // [0, 1) within the reference loop
  const Pose& reference;               // the reference pose at this phase (looped, root carried forward)
};

template <HumanoidSkeleton S>
class MotionPolicy {
 public:
  virtual ~MotionPolicy() = default;
  // Writes the target pose; `target` has the skeleton's joint count. Must not allocate.
  virtual Status act(const PolicyContext<S>& context, Pose& target) = 0;
  virtual const char* name() const = 0;
};

template <HumanoidSkeleton S>
class ReferenceTrackingPolicy final : public MotionPolicy<S> {
 public:
  Status act(const PolicyContext<S>& c, Pose& target) override {
    std::copy(c.reference.translations.begin(), c.reference.translations.end(), target.translations.begin());
    std::copy(c.reference.rotations.begin(), c.reference.rotations.end(), target.rotations.begin());
    return {};
  }
  const char* name() const override { return "reference"; }
};

// Actuated links in action order (kLinkCount order without the pelvis and the fixed wrists):
// spherical joints take 3 values (an exp-map rotation vector in the Bullet link frame, applied as
// q_target = q_ref * exp(a)), hinges 1 (an angle added to the reference angle).
inline constexpr std::array<std::size_t, 12> kActionLinks = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 12, 13};
inline constexpr std::size_t kObservationSize = 197;
inline constexpr std::size_t kActionSize = 28;

// The observation (kObservationSize values) of the simulated state, in the pelvis heading frame H
// (x = forward, y = up, z = right, origin at the pelvis COM):
//   [0] phase, [1] pelvis COM height above the ground,
//   [2, 47) per link: COM position in H, [47, 107) per link: orientation quaternion (w, x, y, z) of
//   the Bullet link frame in H with w >= 0, [107, 152) per link: linear velocity in H,
//   [152, 197) per link: angular velocity in H. Links in kLinkRoles order.
template <HumanoidSkeleton S>
void policyObservation(const PhysicsHumanoid<S>& h, double phase, std::span<double, kObservationSize> obs, LinkState& state, RoleFrames& frames) {
  h.linkStates(state);
  h.simulatedFrames(frames);
  HeadingFrame hf;
  computeHeadingFrame(frames.pos[0], frames.pos[3], frames.pos[6], hf);
  const glm::dmat3 H(hf.forward, hf.up, hf.right);
  const Quat hq = glm::normalize(glm::quat_cast(H));
  const glm::dmat3 Ht = glm::transpose(H);
  const Vec3 origin = state.pos[0];
  obs[0] = phase;
  obs[1] = origin.y - h.groundHeight();
  for (std::size_t l = 0; l < kLinkCount; ++l) {
    const Vec3 p = Ht * (state.pos[l] - origin);
    Quat q = glm::normalize(glm::conjugate(hq) * state.rot[l]);
    if (q.w < 0) q = -q;
    const Vec3 v = Ht * state.vel[l], w = Ht * state.omega[l];
    for (int k = 0; k < 3; ++k) {
      obs[2 + 3 * l + k] = p[k];
      obs[107 + 3 * l + k] = v[k];
      obs[152 + 3 * l + k] = w[k];
    }
    obs[47 + 4 * l + 0] = q.w;
    obs[47 + 4 * l + 1] = q.x;
    obs[47 + 4 * l + 2] = q.y;
    obs[47 + 4 * l + 3] = q.z;
  }
}

// target = reference with the action's joint offsets (see kActionLinks). `frames` is scratch.
template <HumanoidSkeleton S>
void applyJointOffsets(const PhysicsHumanoid<S>& h, const Pose& reference, std::span<const double, kActionSize> action, Pose& target,
                       RoleFrames& frames) {
  h.roleFrames(reference, frames);
  std::array<Quat, kLinkCount> rel{};
  for (std::size_t l = 1; l < kLinkCount; ++l) rel[l] = glm::conjugate(frames.rot[kLinkParents[l]]) * frames.rot[l];
  std::size_t k = 0;
  for (std::size_t l : kActionLinks) {
    const LinkModel& m = h.link(l);
    Quat offset;
    if (m.kind == JointKind::kSpherical) {
      offset = detail::expQuat(Vec3(action[k], action[k + 1], action[k + 2]));
      k += 3;
    } else {
      offset = axisAngle(m.hingeAxis, action[k]);
      k += 1;
    }
    rel[l] = glm::normalize(rel[l] * m.jointToBody * offset * glm::conjugate(m.jointToBody));
  }
  for (std::size_t l = 1; l < kLinkCount; ++l) frames.rot[l] = glm::normalize(frames.rot[kLinkParents[l]] * rel[l]);
  h.poseFromFrames(reference, frames, target);
}

template <HumanoidSkeleton S>
class MlpResidualPolicy final : public MotionPolicy<S> {
 public:
  // The MLP must map kObservationSize inputs to kActionSize outputs; anything else is refused.
  static Result<std::unique_ptr<MlpResidualPolicy>> create(Mlp mlp, const PhysicsHumanoid<S>& humanoid, std::string source = "<mlp>") {
    if (mlp.inputSize() != kObservationSize || mlp.outputSize() != kActionSize)
      return makeError(ErrorCode::kValidationError, source + ": policy MLP must map " + std::to_string(kObservationSize) + " observations to " +
                                                        std::to_string(kActionSize) + " joint offsets for this humanoid, got " +
                                                        std::to_string(mlp.inputSize()) + " -> " + std::to_string(mlp.outputSize()));
    (void)humanoid;  // every PhysicsHumanoid has the same 197/28 layout; the policy keeps no pointer to it
    return std::unique_ptr<MlpResidualPolicy>(new MlpResidualPolicy(std::move(mlp)));
  }
  static Result<std::unique_ptr<MlpResidualPolicy>> load(const std::filesystem::path& path, const PhysicsHumanoid<S>& humanoid) {
    auto mlp = loadMlp(path);
    if (!mlp) return mlp.error();
    return create(std::move(mlp).value(), humanoid, path.string());
  }

  Status act(const PolicyContext<S>& c, Pose& target) override {
    policyObservation(c.humanoid, c.phase, obs_, state_, frames_);
    if (auto st = mlp_.predict(std::span<const double>(obs_), std::span<double>(action_), ws_); !st) return st;
    for (double a : action_)
      if (!std::isfinite(a)) return makeError(ErrorCode::kInvalidArgument, "policy MLP produced a non-finite joint offset");
    applyJointOffsets(c.humanoid, c.reference, action_, target, frames_);
    return {};
  }
  const char* name() const override { return "mlp"; }
  const std::array<double, kObservationSize>& lastObservation() const { return obs_; }
  const std::array<double, kActionSize>& lastAction() const { return action_; }

 private:
  explicit MlpResidualPolicy(Mlp mlp) : mlp_(std::move(mlp)) { ws_ = mlp_.makeWorkspace(); }
  Mlp mlp_;
  Mlp::Workspace ws_;
  std::array<double, kObservationSize> obs_{};
  std::array<double, kActionSize> action_{};
  LinkState state_;
  RoleFrames frames_;
};

}  // namespace eemc::physics
