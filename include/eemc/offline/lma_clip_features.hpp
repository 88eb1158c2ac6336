#pragma once
// LMA features of whole clips and of skeleton poses, and the features CSV: the one format between
// `eemc features` and the trainer (tools/train reads it; docs/features.md), so they never compute apart.
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include <eemc/analysis/lma_feature_extractor.hpp>
#include <eemc/bvh/bvh.hpp>
#include <eemc/core/lma_feature_set.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/offline/role_track.hpp>

namespace eemc {

// Every keyframe of a role track (uniform frame time). Errors name the frame.
inline Result<std::vector<LmaKeyframe>> extractClipFeatures(const RoleTrack& track) {
  return extractLmaFeatures(track.frames, track.frameTime, track.bodyScale, track.restSpine);
}

// Every keyframe of a BVH clip: roles, body scale and canonical positions from the skeleton.
inline Result<std::vector<LmaKeyframe>> extractClipFeatures(const BvhClip& clip) {
  auto track = roleTrackOf(clip);
  if (!track) return track.error();
  return extractClipFeatures(*track);
}

// An extractor for a skeleton: its body scale and rest spine, from its rest pose. Allocates (once per
// skeleton); use it, or the same two values, for every stream read through pushPose.
template <HumanoidSkeleton S>
Result<LmaFeatureExtractor> lmaFeatureExtractorFor(const S& skeleton) {
  if (Status s = validateRoles(skeleton); !s) return s.error();
  const PerRole<Vec3> rest = restRolePositions(skeleton);
  return LmaFeatureExtractor::create(bodyScaleFromRest(rest), restSpineFromRest(rest));
}

// Streaming from an engine pose: forward kinematics into the caller's scratch spans (jointCount()
// each), canonical role positions, then push. Allocation-free; checks roles, pose and spans first.
template <HumanoidSkeleton S>
Result<bool> pushPose(LmaFeatureExtractor& extractor, const S& skeleton, std::span<const Vec3> localTranslations,
                      std::span<const Quat> localRotations, double dt, std::span<Vec3> worldPositions, std::span<Quat> worldRotations) {
  if (Status s = validateRoles(skeleton); !s) return s.error();
  if (Status s = validatePose(skeleton, localTranslations, localRotations); !s) return s.error();
  const auto n = static_cast<std::size_t>(SkeletonTraits<S>::jointCount(skeleton));
  if (worldPositions.size() < n || worldRotations.size() < n)
    return makeError(ErrorCode::kInvalidArgument, "LMA pushPose: scratch spans are smaller than the skeleton");
  forwardKinematics(skeleton, localTranslations, localRotations, worldPositions, worldRotations);
  PerRole<Vec3> roles;
  canonicalRolePositions(skeleton, std::span<const Vec3>(worldPositions.data(), n), roles);
  return extractor.push(roles, dt);
}

// CSV: header "t_start,t_end,<25 feature names>", one row per keyframe, 9 significant digits.
inline std::string lmaCsvHeader() {
  std::string h = "t_start,t_end";
  for (auto name : kLmaFeatureNames) (h += ',') += name;
  return h;
}

inline void appendLmaCsvRow(std::string& out, const LmaKeyframe& k) {
  char buf[32];
  auto put = [&](double v, bool comma) {
    std::snprintf(buf, sizeof buf, "%.9g", v);
    if (comma) out += ',';
    out += buf;
  };
  put(k.tStart, false);
  put(k.tEnd, true);
  for (float f : k.features) put(f, true);
  out += '\n';
}

inline std::string formatLmaCsv(std::span<const LmaKeyframe> keyframes) {
  std::string out = lmaCsvHeader() + "\n";
  out.reserve(out.size() + keyframes.size() * 27 * 14);
  for (const auto& k : keyframes) appendLmaCsvRow(out, k);
  return out;
}

// Temporary file beside `path`, then rename: a failed write never leaves a partial CSV.
inline Status writeLmaCsvFile(const std::string& path, std::span<const LmaKeyframe> keyframes) {
  return writeFileAtomically(path, formatLmaCsv(keyframes));
}

}  // namespace eemc
