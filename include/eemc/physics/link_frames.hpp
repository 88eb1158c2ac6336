#pragma once
// LinkFrames: the physics character's links on a rig (docs/physics.md, The humanoid). Each link is a
// role joint (body_model.hpp, kLinkRoles); a link's frame is its joint's world frame with the rest
// pose's turn taken out, so a rig's bind frames change nothing and joint angles count from the rest
// pose (knees and elbows straight), in EEMC's canonical frame (Y up, metres). Converts the rig's poses
// to link frames and back, and measures what fitting the body model asks of the rig.
#include <algorithm>
#include <array>
#include <span>
#include <string>
#include <vector>

#include <eemc/core/heading_frame.hpp>
#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/math.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/core/result.hpp>
#include <eemc/core/right_handed_view.hpp>
#include <eemc/core/skeleton_traits.hpp>
#include <eemc/physics/body_model.hpp>

namespace eemc::physics {

// S: any rig with SkeletonTraits (skeleton_traits.hpp): bind rotations, up axis, units and handedness
// are the rig's own; poses in and out are the rig's.
template <HumanoidSkeleton S>
class LinkFrames {
 public:
  // What the links are measured on: the rig, or its right-handed view (right_handed_view.hpp).
  using Rig = typename RightHandedRig<S>::View;

  // `skeleton` must outlive the frames. mapRoles() must succeed before anything else is asked.
  explicit LinkFrames(const S& skeleton) : skeleton_(&skeleton), work_(skeleton), frame_(canonicalFrameOf(skeleton)) {
    const int n = SkeletonTraits<S>::jointCount(skeleton);
    worldPos_.resize(n);
    worldRot_.resize(n);
    linkOfJoint_.assign(n, -1);
    if (work_.mirrors()) rigPose_ = Pose(n);
  }
  explicit LinkFrames(const S&& skeleton) = delete;
  LinkFrames(const LinkFrames&) = delete;
  LinkFrames& operator=(const LinkFrames&) = delete;

  // Finds each link's joint: every role mapped, no joint for two roles, each role's joint below its
  // parent role's. Then the rest pose's turns and body scale.
  Status mapRoles() {
    for (std::size_t l = 0; l < kLinkCount; ++l) {
      const int j = RT::roleJoint(rig(), kLinkRoles[l]);
      joints_[l] = j;
      if (j < 0 || j >= RT::jointCount(rig()))
        return makeError(ErrorCode::kValidationError, "physics: role " + std::string(roleName(kLinkRoles[l])) + " is not mapped to a joint");
      if (linkOfJoint_[j] >= 0) return makeError(ErrorCode::kValidationError, "physics: two roles map to " + jointLabel(j));
      linkOfJoint_[j] = static_cast<int>(l);
    }
    for (std::size_t l = 1; l < kLinkCount; ++l) {
      const std::size_t parent = static_cast<std::size_t>(kLinkParents[l]);
      int j = RT::parent(rig(), joints_[l]);
      while (j >= 0 && j != joints_[parent]) j = RT::parent(rig(), j);
      if (j < 0)
        return makeError(ErrorCode::kValidationError, "physics: " + jointLabel(joints_[l]) + " (" + std::string(roleName(kLinkRoles[l])) +
                                                          ") does not descend from the " + std::string(roleName(kLinkRoles[parent])) + " joint");
    }
    PerRole<Vec3> rest{};  // role positions of the rest pose, for the body scale
    const Pose rp = restPose(rig());
    forwardKinematics(rig(), rp, worldPos_, worldRot_);
    for (std::size_t l = 0; l < kLinkCount; ++l) restTurn_[l] = glm::conjugate(worldRot_[joints_[l]]);
    canonicalRolePositions(rig(), worldPos_, rest);
    restBodyScale_ = bodyScaleFromRest(rest);
    return {};
  }

  const S& skeleton() const { return *skeleton_; }
  const Rig& rig() const { return work_.view(); }
  // The rig joint of each link.
  const std::array<int, kLinkCount>& joints() const { return joints_; }
  // The link of rig joint j; -1 for a joint that is no role's.
  int linkOfJoint(int j) const { return linkOfJoint_[j]; }
  // L of the rest pose (heading_frame.hpp, bodyScaleFromRest).
  double restBodyScale() const { return restBodyScale_; }

  // The link frames of a pose of the rig.
  void roleFrames(const Pose& pose, RoleFrames& out) const {
    forwardKinematics(rig(), inRig(pose), worldPos_, worldRot_);
    const Quat rc = frame_.rotationToCanonical();
    for (std::size_t l = 0; l < kLinkCount; ++l) {
      const int j = joints_[l];
      out.pos[l] = frame_.toCanonical(worldPos_[j]);
      out.rot[l] = glm::normalize(rc * worldRot_[j] * restTurn_[l]);
    }
  }

  // Writes a skeleton pose with the given link frames: role joints get the rotations of `fr` (fixed
  // links keep `base`'s), every other joint keeps `base`'s local values, and the root translation
  // moves so that the pelvis lands on fr.pos[0]. `out` may alias `base`.
  void poseFromFrames(const Pose& base, const RoleFrames& fr, Pose& out) const {
    if (work_.mirrors()) {
      work_.convertPose(base, rigPose_);
      poseFromFramesInRig(rigPose_, fr, rigPose_);
      work_.convertPose(rigPose_, out);
    } else {
      poseFromFramesInRig(base, fr, out);
    }
  }
  // poseFromFrames() on a pose of the working rig.
  void poseFromFramesInRig(const Pose& base, const RoleFrames& fr, Pose& out) const {
    const int n = RT::jointCount(rig());
    if (&out != &base) {
      std::copy(base.translations.begin(), base.translations.end(), out.translations.begin());
      std::copy(base.rotations.begin(), base.rotations.end(), out.rotations.begin());
    }
    const Quat rcInv = glm::conjugate(frame_.rotationToCanonical());
    for (int j = 0; j < n; ++j) {
      const int p = RT::parent(rig(), j);
      const int l = linkOfJoint_[j];
      if (l >= 0 && kLinkKinds[static_cast<std::size_t>(l)] != JointKind::kFixed) {
        const Quat wantNative = glm::normalize(rcInv * fr.rot[l] * glm::conjugate(restTurn_[l]));
        out.rotations[j] = p < 0 ? wantNative : glm::normalize(glm::conjugate(worldRot_[p]) * wantNative);
      }
      worldRot_[j] = p < 0 ? out.rotations[j] : glm::normalize(worldRot_[p] * out.rotations[j]);
      worldPos_[j] = p < 0 ? out.translations[j] : worldPos_[p] + worldRot_[p] * out.translations[j];
    }
    const Vec3 want = frame_.fromCanonical(fr.pos[0]);
    out.translations[0] += want - worldPos_[joints_[0]];
  }

  // The first joint just below link l's joint that is no role's and has a length (the head beyond
  // the neck, the toes beyond an ankle); -1 when there is none.
  int childJoint(std::size_t l) const {
    for (int j = 0; j < RT::jointCount(rig()); ++j)
      if (RT::parent(rig(), j) == joints_[l] && linkOfJoint_[j] < 0 && glm::length(Vec3(RT::restOffset(rig(), j))) > 1e-9) return j;
    return -1;
  }
  // Joint j's world position in a pose of the rig (canonical frame).
  Vec3 jointPosition(const Pose& pose, int j) const {
    forwardKinematics(rig(), inRig(pose), worldPos_, worldRot_);
    return frame_.toCanonical(worldPos_[j]);
  }

  // The child joints of the links (childJoint) over a reference motion, as fitBodyModel asks for them.
  class ChildJoints {
   public:
    ChildJoints(const LinkFrames& frames, std::span<const Pose> reference) : frames_(&frames), reference_(reference) {
      for (std::size_t l = 0; l < kLinkCount; ++l) joint_[l] = frames.childJoint(l);
    }
    bool has(std::size_t l) const { return joint_[l] >= 0; }
    Vec3 at(std::size_t l, std::size_t frame) const { return frames_->jointPosition(reference_[frame], joint_[l]); }

   private:
    const LinkFrames* frames_;
    std::span<const Pose> reference_;
    std::array<int, kLinkCount> joint_{};
  };

 private:
  using RT = SkeletonTraits<Rig>;

  // A pose of the rig as the working rig has it (a left-handed rig's mirrored into scratch).
  const Pose& inRig(const Pose& pose) const {
    if (!work_.mirrors()) return pose;
    work_.convertPose(pose, rigPose_);
    return rigPose_;
  }
  // For errors: the joint's name when the rig has names, else its index.
  std::string jointLabel(int j) const {
    if constexpr (requires(const S& x) { std::string(x.jointName(j)); })
      return "joint '" + std::string(skeleton_->jointName(j)) + "'";
    else
      return "joint " + std::to_string(j);
  }

  const S* skeleton_;
  RightHandedRig<S> work_;
  CanonicalFrame frame_;
  std::array<int, kLinkCount> joints_{};
  std::vector<int> linkOfJoint_;
  std::array<Quat, kLinkCount> restTurn_{};  // per link: the inverse of its joint's world rotation at rest (native axes)
  double restBodyScale_ = 1.0;

  // Scratch (mutable: conversions are logically const).
  mutable Pose rigPose_;  // a left-handed rig's pose, mirrored
  mutable std::vector<Vec3> worldPos_;
  mutable std::vector<Quat> worldRot_;
};

}  // namespace eemc::physics
