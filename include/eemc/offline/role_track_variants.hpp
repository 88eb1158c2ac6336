#pragma once
// The same walk, changed in ways that should not change which emotion it reads as: mirrored left for
// right, played backwards in time (a backward walk), played faster or slower, walked along a circle.
// The classifier's robustness checks (`eemc variants`) and the trainer's augmentation (`eemc features
// --variant`) build them here, on the canonical role positions, so both see exactly the same motion.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/impl/number_text.hpp>
#include <eemc/core/math.hpp>
#include <eemc/core/result.hpp>
#include <eemc/offline/role_track.hpp>

namespace eemc {

inline constexpr std::pair<Role, Role> kMirroredRolePairs[] = {{Role::kLeftHip, Role::kRightHip},     {Role::kLeftKnee, Role::kRightKnee},
                                                               {Role::kLeftAnkle, Role::kRightAnkle}, {Role::kLeftShoulder, Role::kRightShoulder},
                                                               {Role::kLeftElbow, Role::kRightElbow}, {Role::kLeftWrist, Role::kRightWrist}};

// Reflected in the vertical plane x = 0 of the canonical frame, left and right roles swapped: the walk
// a mirror shows (its left foot is the original's right).
inline RoleTrack mirroredRoleTrack(RoleTrack track) {
  for (auto& roles : track.frames) {
    for (Vec3& p : roles) p.x = -p.x;
    for (auto [l, r] : kMirroredRolePairs) std::swap(roles[index(l)], roles[index(r)]);
  }
  return track;
}

// The frames in reverse order: the body faces where it did, and walks backwards.
inline RoleTrack reversedRoleTrack(RoleTrack track) {
  std::reverse(track.frames.begin(), track.frames.end());
  return track;
}

// Played `rate` times as fast (1.15: 15 % faster), resampled at the track's own frame time by linear
// interpolation between neighbouring frames. Positions, not poses, are interpolated: at 30 fps the
// chord between two frames is within a millimetre of the arc a joint swings along.
inline Result<RoleTrack> retimedRoleTrack(const RoleTrack& track, double rate) {
  if (!(rate >= 0.25 && rate <= 4.0))
    return makeError(ErrorCode::kInvalidArgument, "retimedRoleTrack: rate must be within [0.25, 4], got " + std::to_string(rate));
  RoleTrack out;
  out.frameTime = track.frameTime;
  out.bodyScale = track.bodyScale;
  out.restSpine = track.restSpine;
  if (track.frames.size() < 2) {
    out.frames = track.frames;
    return out;
  }
  const double last = static_cast<double>(track.frames.size() - 1);
  const auto count = static_cast<std::size_t>(std::floor(last / rate)) + 1;
  out.frames.resize(count);
  for (std::size_t f = 0; f < count; ++f) {
    const double at = std::min(last, static_cast<double>(f) * rate);
    const auto i = std::min(static_cast<std::size_t>(at), track.frames.size() - 2);
    const double w = at - static_cast<double>(i);
    for (std::size_t r = 0; r < kRoleCount; ++r) out.frames[f][r] = glm::mix(track.frames[i][r], track.frames[i + 1][r], w);
  }
  return out;
}

// The first `frames` frames left out: the same walk, its stream started later, so every keyframe
// window closes at another point of the gait cycle.
inline Result<RoleTrack> delayedRoleTrack(RoleTrack track, double frames) {
  if (!(frames >= 0.0 && frames <= 1000.0) || frames != std::floor(frames))
    return makeError(ErrorCode::kInvalidArgument, "delayedRoleTrack: frames must be a whole number within [0, 1000], got " + std::to_string(frames));
  const auto k = std::min(static_cast<std::size_t>(frames), track.frames.size());
  track.frames.erase(track.frames.begin(), track.frames.begin() + static_cast<std::ptrdiff_t>(k));
  return track;
}

// Each frame turned about the vertical through its pelvis by `radiansPerSecond` times its time, and
// placed so the pelvis walks the original's horizontal steps along the turned heading: the same walk
// along a circle (0.6 rad/s closes one every 10.5 s).
inline RoleTrack turnedRoleTrack(const RoleTrack& track, double radiansPerSecond) {
  RoleTrack out = track;
  auto turn = [](const Vec3& p, double a) { return Vec3(std::cos(a) * p.x + std::sin(a) * p.z, p.y, -std::sin(a) * p.x + std::cos(a) * p.z); };
  Vec3 at(0.0);
  for (std::size_t f = 0; f < track.frames.size(); ++f) {
    const double a = radiansPerSecond * track.frameTime * static_cast<double>(f);
    const Vec3 pelvis = track.frames[f][index(Role::kPelvis)];
    if (f == 0)
      at = pelvis;
    else
      at += turn(pelvis - track.frames[f - 1][index(Role::kPelvis)], a);
    for (std::size_t r = 0; r < kRoleCount; ++r) out.frames[f][r] = Vec3(at.x, pelvis.y, at.z) + turn(track.frames[f][r] - pelvis, a);
  }
  return out;
}

// The variants by name, as `eemc features --variant` and `eemc variants` spell them: "mirrored",
// "reversed", "tempo:R" (R times as fast), "turning:W" (W rad/s), "delayed:K" (K frames later);
// "original" changes nothing.
inline Result<RoleTrack> roleTrackVariant(const RoleTrack& track, std::string_view name) {
  auto number = [&](std::string_view prefix) -> std::optional<double> {
    if (name.substr(0, prefix.size()) != prefix) return std::nullopt;
    double v = 0.0;
    if (!detail::parseWholeNumber(name.substr(prefix.size()), v) || !std::isfinite(v)) return std::nullopt;
    return v;
  };
  if (name == "original") return track;
  if (name == "mirrored") return mirroredRoleTrack(track);
  if (name == "reversed") return reversedRoleTrack(track);
  if (auto r = number("tempo:")) return retimedRoleTrack(track, *r);
  if (auto k = number("delayed:")) return delayedRoleTrack(track, *k);
  if (auto w = number("turning:")) {
    if (std::abs(*w) > 3.0) return makeError(ErrorCode::kInvalidArgument, "variant " + std::string(name) + ": a turn rate must be within 3 rad/s");
    return turnedRoleTrack(track, *w);
  }
  return makeError(ErrorCode::kInvalidArgument,
                   "unknown variant '" + std::string(name) + "' (original, mirrored, reversed, tempo:R, turning:W, delayed:K)");
}

}  // namespace eemc
