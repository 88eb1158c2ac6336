#pragma once
// A clip as the analysis sees it: the 15 role positions per frame in the canonical frame
// (Y up, metres), with the frame time and body scale L.
#include <span>
#include <vector>

#include <eemc/analysis/lma_feature_extractor.hpp>
#include <eemc/bvh/bvh.hpp>
#include <eemc/core/pose.hpp>

namespace eemc {

struct RoleTrack {
  double frameTime = 0.0;
  double bodyScale = 0.0;                        // L, metres
  LmaRestSpine restSpine = kReferenceRestSpine;  // the skeleton's, for the feature extractor
  std::vector<PerRole<Vec3>> frames;
};

inline Status checkBodyScaleValue(double L) {
  if (!std::isfinite(L))
    return makeError(ErrorCode::kValidationError, "skeleton: leg length (body scale L) is not finite; a rest offset of the legs overflows");
  if (!(L > 1e-6))
    return makeError(ErrorCode::kValidationError, "skeleton: leg length (body scale L) is zero; hips, knees and ankles coincide in the rest pose");
  return {};
}

template <HumanoidSkeleton S>
Status checkBodyScale(const S& skeleton, double& L) {
  L = bodyScaleOf(skeleton);
  return checkBodyScaleValue(L);
}

inline Result<RoleTrack> roleTrackOf(const BvhClip& clip) {
  const Skeleton& s = clip.skeleton;
  if (!s.hasRoles()) return makeError(ErrorCode::kNotFound, s.roleMappingError());
  RoleTrack track;
  track.frameTime = clip.frameTime;
  const PerRole<Vec3> rest = restRolePositions(s);  // one rest pose for the body scale and the spine
  track.bodyScale = bodyScaleFromRest(rest);
  if (auto st = checkBodyScaleValue(track.bodyScale); !st) return st.error();
  track.restSpine = restSpineFromRest(rest);
  track.frames.resize(static_cast<std::size_t>(clip.frameCount));
  Pose pose(s.jointCount());
  std::vector<Vec3> wp(static_cast<std::size_t>(s.jointCount()));
  std::vector<Quat> wr(wp.size());
  for (int f = 0; f < clip.frameCount; ++f) {
    clip.poseInto(f, pose);
    forwardKinematics(s, pose, wp, wr);
    canonicalRolePositions(s, wp, track.frames[static_cast<std::size_t>(f)]);
  }
  return track;
}

}  // namespace eemc
