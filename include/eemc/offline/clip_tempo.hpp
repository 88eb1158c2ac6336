#pragma once
// Tempo for whole clips, offline (docs/method.md, "Tempo"): a clip played faster or
// slower (retimeClip), its steps made longer or shorter with the planted feet kept planted
// (scaleStepLength), and both from a TempoSuggestion (applyTempo). These change the clip's duration
// and the root's path, which a game owns at run time; so they are options for offline restyling and
// never implied by an edit.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <eemc/bvh/bvh.hpp>
#include <eemc/core/heading_frame.hpp>
#include <eemc/core/skeleton_traits.hpp>
#include <eemc/edit/foot_plant_filter.hpp>
#include <eemc/ik/two_bone_ik.hpp>
#include <eemc/models/expression_layer.hpp>
#include <eemc/offline/role_track.hpp>

namespace eemc {

// The clip played `rate` times as fast (below 1: slower), resampled at its own frame time: positions
// interpolated linearly, rotations by slerp. Cadence and speed change by `rate`, step length does not.
// Changes the clip's duration and the root's speed, so it is an option for offline use, never implied.
inline Result<BvhClip> retimeClip(const BvhClip& clip, double rate) {
  if (!(rate >= 0.1 && rate <= 10.0))
    return makeError(ErrorCode::kInvalidArgument, "retime: the rate must be in [0.1, 10], got " + std::to_string(rate));
  if (clip.frameCount < 2) return clip;
  const Skeleton& s = clip.skeleton;
  const int frames = static_cast<int>(std::floor(static_cast<double>(clip.frameCount - 1) / rate)) + 1;
  BvhClip out = clip;
  out.frameCount = frames;
  out.values.assign(static_cast<std::size_t>(frames) * static_cast<std::size_t>(s.channelCount()), 0.0);
  Pose a(s.jointCount()), b(s.jointCount()), p(s.jointCount());
  for (int i = 0; i < frames; ++i) {
    const double t = std::min(static_cast<double>(clip.frameCount - 1), i * rate);
    const int f0 = std::min(clip.frameCount - 2, static_cast<int>(std::floor(t)));
    const double w = t - f0;
    clip.poseInto(f0, a);
    clip.poseInto(f0 + 1, b);
    for (int j = 0; j < s.jointCount(); ++j) {
      const auto k = static_cast<std::size_t>(j);
      p.translations[k] = a.translations[k] + w * (b.translations[k] - a.translations[k]);
      p.rotations[k] = glm::slerp(a.rotations[k], b.rotations[k], w);
    }
    out.setFrameFromPose(i, p);
  }
  return out;
}

namespace detail {

// The joints scaleStepLength moves: the pelvis, which carries the travel (a rig's root joint may stand
// still at the origin), and each leg.
struct StepJoints {
  int pelvis = -1;
  int hip[2] = {-1, -1}, knee[2] = {-1, -1}, ankle[2] = {-1, -1};
};

inline Result<StepJoints> stepJointsOf(const Skeleton& s) {
  using T = SkeletonTraits<Skeleton>;
  StepJoints j;
  j.pelvis = T::roleJoint(s, Role::kPelvis);
  if (j.pelvis < 0) return makeError(ErrorCode::kValidationError, "step length: the skeleton needs a pelvis");
  const Role hipRoles[2] = {Role::kLeftHip, Role::kRightHip}, kneeRoles[2] = {Role::kLeftKnee, Role::kRightKnee},
             ankleRoles[2] = {Role::kLeftAnkle, Role::kRightAnkle};
  for (int side = 0; side < 2; ++side) {
    j.hip[side] = T::roleJoint(s, hipRoles[side]);
    j.knee[side] = T::roleJoint(s, kneeRoles[side]);
    j.ankle[side] = T::roleJoint(s, ankleRoles[side]);
    if (j.hip[side] < 0 || j.knee[side] < 0 || j.ankle[side] < 0)
      return makeError(ErrorCode::kValidationError, "step length: the skeleton needs hips, knees and ankles");
  }
  return j;
}

// The heading's forward direction in the horizontal plane (unit; +Z where the heading is vertical).
inline Vec3 horizontalForward(const HeadingFrame& heading) {
  Vec3 forward(heading.forward.x, 0.0, heading.forward.z);
  const double fl = glm::length(forward);
  return fl > 1e-9 ? forward / fl : Vec3(0.0, 0.0, 1.0);
}

// One frame's pose as scaleStepLength edits it, with its world transforms (native) kept current.
class StepPoseEditor {
 public:
  StepPoseEditor(const Skeleton& s, const StepJoints& joints)
      : s_(s), frame_(canonicalFrameOf(s)), joints_(joints), pose_(s.jointCount()), wp_(static_cast<std::size_t>(s.jointCount())), wr_(wp_.size()) {}

  Pose& pose() { return pose_; }
  void forward() { forwardKinematics(s_, pose_, wp_, wr_); }

  // Moves the pelvis by `rootShift` (canonical).
  void shiftRoot(const Vec3& rootShift) {
    const auto pe = static_cast<std::size_t>(joints_.pelvis);
    const Vec3 shift = frame_.directionFromCanonical(rootShift / frame_.metresPerUnit);
    const int parent = T::parent(s_, joints_.pelvis);
    pose_.translations[pe] += parent >= 0 ? glm::conjugate(wr_[static_cast<std::size_t>(parent)]) * shift : shift;
    forward();
  }

  // Solves one leg onto its ankle's target (canonical) by two-bone IK, the knee bending in its own
  // plane (hinted toward `kneeHint`), the foot keeping its world orientation.
  void solveLeg(int side, const Vec3& target, const Vec3& kneeHint) {
    const auto h = static_cast<std::size_t>(joints_.hip[side]), k = static_cast<std::size_t>(joints_.knee[side]),
               an = static_cast<std::size_t>(joints_.ankle[side]);
    const Quat ankleWorld = wr_[an];
    TwoBoneIkInput in;
    in.start = frame_.toCanonical(wp_[h]);
    in.mid = frame_.toCanonical(wp_[k]);
    in.end = frame_.toCanonical(wp_[an]);
    in.target = target;
    in.pole = in.mid + (in.mid - 0.5 * (in.start + in.end));
    in.bendHint = kneeHint;
    in.hingeAxis = glm::cross(in.mid - in.start, in.end - in.mid);
    const double hl = glm::length(in.hingeAxis);
    in.hingeAxis = hl > 1e-9 ? in.hingeAxis / std::max(hl, glm::length(in.mid - in.start) * glm::length(in.end - in.mid)) : Vec3(0.0);
    const TwoBoneIkResult res = solveTwoBoneIk(in);
    const int hp = T::parent(s_, joints_.hip[side]);
    const Quat hipParent = hp >= 0 ? wr_[static_cast<std::size_t>(hp)] : Quat(1, 0, 0, 0);
    pose_.rotations[h] = applyWorldRotationDelta(pose_.rotations[h], hipParent, native(res.startDelta));
    forward();
    const int kp = T::parent(s_, joints_.knee[side]);
    pose_.rotations[k] = applyWorldRotationDelta(pose_.rotations[k], wr_[static_cast<std::size_t>(kp)], native(res.midDelta));
    forward();
    const int ap = T::parent(s_, joints_.ankle[side]);
    pose_.rotations[an] = glm::normalize(glm::conjugate(wr_[static_cast<std::size_t>(ap)]) * ankleWorld);
    forward();
  }

 private:
  using T = SkeletonTraits<Skeleton>;
  // The IK's deltas are canonical rotations; in the skeleton's own axes they are the same turns.
  Quat native(const Quat& q) const { return Quat(q.w, Vec3(frame_.directionFromCanonical(Vec3(q.x, q.y, q.z)))); }

  const Skeleton& s_;
  CanonicalFrame frame_;
  StepJoints joints_;
  Pose pose_;
  std::vector<Vec3> wp_;
  std::vector<Quat> wr_;
};

}  // namespace detail

// The clip with its steps `ratio` times as long at the same timing: the root's travel over the ground
// is scaled by `ratio` about its first position, each ankle's offset from the root along the heading
// by the same ratio, and the legs reach the new ankle positions by two-bone IK (the knee bending in
// its own plane, the foot keeping its world orientation). A planted foot keeps its place: the ankles'
// offsets are latched in contact and eased in swing (FootPlantFilter), so only swinging feet take
// the shorter or longer steps. Heights, the upper body and the heading are left as they are.
inline Result<BvhClip> scaleStepLength(const BvhClip& clip, double ratio) {
  if (!(ratio >= 0.25 && ratio <= 4.0))
    return makeError(ErrorCode::kInvalidArgument, "step length: the ratio must be in [0.25, 4], got " + std::to_string(ratio));
  if (ratio == 1.0 || clip.frameCount < 2) return clip;
  auto track = roleTrackOf(clip);
  if (!track) return track.error();
  auto joints = detail::stepJointsOf(clip.skeleton);
  if (!joints) return joints.error();
  const Role ankleRoles[2] = {Role::kLeftAnkle, Role::kRightAnkle};
  const double plantScale = track->bodyScale / kReferenceBodyScale;  // FootPlantFilter's s
  BvhClip out = clip;
  detail::StepPoseEditor editor(clip.skeleton, *joints);
  HeadingFrame heading;
  FootPlantFilter plant;
  Vec3 start(0.0);
  for (int f = 0; f < clip.frameCount; ++f) {
    const auto& roles = track->frames[static_cast<std::size_t>(f)];
    followHeadingFrame(roles, heading);
    clip.poseInto(f, editor.pose());
    editor.forward();
    const Vec3 rootNow = roles[index(Role::kPelvis)];
    if (f == 0) start = rootNow;
    // The root's travel scaled about the start, in the horizontal plane (canonical: y up, metres).
    Vec3 rootShift = (ratio - 1.0) * (rootNow - start);
    rootShift.y = 0.0;
    const Vec3 forward = detail::horizontalForward(heading);
    Vec3 target[2];
    for (int side = 0; side < 2; ++side) {
      const Vec3 a = roles[index(ankleRoles[side])];
      const double along = glm::dot(a - rootNow, forward);
      const Vec3 free = rootShift + (ratio - 1.0) * along * forward;  // where the scaled walk puts this ankle, as an offset
      target[side] = a + plant.filter(side, a, free, f == 0 ? 0.0 : clip.frameTime, plantScale);
    }
    // Move the root, then solve each leg onto its ankle's target.
    editor.shiftRoot(rootShift);
    for (int side = 0; side < 2; ++side) editor.solveLeg(side, target[side], forward);
    out.setFrameFromPose(f, editor.pose());
  }
  return out;
}

// A suggestion applied to a clip: the steps scaled first (at the clip's own timing), then the clip
// played at the suggested rate, so cadence changes by playbackRate and speed by playbackRate times
// stepLengthScale.
inline Result<BvhClip> applyTempo(const BvhClip& clip, const TempoSuggestion& tempo) {
  auto scaled = scaleStepLength(clip, std::clamp(tempo.stepLengthScale, 0.25, 4.0));
  if (!scaled) return scaled.error();
  return retimeClip(*scaled, std::clamp(tempo.playbackRate, 0.1, 10.0));
}

}  // namespace eemc
