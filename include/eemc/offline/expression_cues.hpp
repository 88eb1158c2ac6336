#pragma once
// What a person reads in a walk, measured: posture cues (clip means in the heading frame) and tempo
// cues, and the gap closure that says how far an edit moved from its input toward an actor's clip of
// the emotion. Lengths are in units of the body scale L; angles in degrees.
//
// Gap closure per cue: 1 - |edit - actor| / |input - actor|, clipped to [-1, 1]: 1 lands on the actor,
// 0 is no change (or a change as far the other way), -1 twice as far from the actor as the input.
// Only cues on which the actor differs from the input noticeably count (the thresholds below, set at
// the Bandai-Namco scale L = 0.80 m and scaled with L).
#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>
#include <vector>

#include <eemc/bvh/bvh.hpp>
#include <eemc/edit/expression_rig.hpp>
#include <eemc/offline/expression_learning.hpp>
#include <eemc/offline/role_track.hpp>

namespace eemc {

enum class ExpressionCue : std::uint8_t {
  kTrunkLean,
  kUpperTrunkLean,
  kHeadLean,
  kHeadHeight,
  kPelvisHeight,
  kWristToPelvis,
  kWristLateral,
  kElbowLateral,
  kWristHeight,
  kWristForward,
  kArmSwing,
  kElbowFlexion,
  kKneeFlexion,
  kStanceWidth,
  kPelvisBounce,
  kSpeed,
  kCadence,
  kStepLength
};
inline constexpr std::size_t kExpressionCueCount = 18;
inline constexpr std::size_t kPostureCueCount = 15;  // the first 15; then tempo

struct ExpressionCueInfo {
  std::string_view name, unit;
  double threshold;  // a noticeable difference, in the cue's unit (lengths: of L)
};
inline constexpr double kCueReferenceL = 0.80;
inline constexpr std::array<ExpressionCueInfo, kExpressionCueCount> kExpressionCues = {{
    {"trunk lean", "deg", 3.0},
    {"upper-trunk lean", "deg", 3.0},
    {"head lean", "deg", 5.0},
    {"head height", "L", 0.02 / kCueReferenceL},
    {"pelvis height", "L", 0.015 / kCueReferenceL},
    {"wrist to pelvis", "L", 0.03 / kCueReferenceL},
    {"wrist lateral", "L", 0.03 / kCueReferenceL},
    {"elbow lateral", "L", 0.03 / kCueReferenceL},
    {"wrist height", "L", 0.03 / kCueReferenceL},
    {"wrist forward", "L", 0.03 / kCueReferenceL},
    {"arm swing", "L", 0.05 / kCueReferenceL},
    {"elbow flexion", "deg", 5.0},
    {"knee flexion", "deg", 4.0},
    {"stance width", "L", 0.03 / kCueReferenceL},
    {"pelvis bounce", "L", 0.015 / kCueReferenceL},
    {"speed", "L/s", 0.10 / kCueReferenceL},
    {"cadence", "steps/min", 6.0},
    {"step length", "L", 0.05 / kCueReferenceL},
}};

using ExpressionCues = std::array<double, kExpressionCueCount>;

namespace detail {
inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(at);
  const double f = at - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
}
inline double sagittalLeanDegrees(const Vec3& local) { return radToDeg(std::atan2(local.z, local.y)); }  // + forward
}  // namespace detail

// One frame's readings, kept so that any span of frames can be summarised (the whole clip, or the
// windows a recogniser reads).
struct ExpressionCueFrame {
  ExpressionCues value{};  // the per-frame cues (mean-type cues; the rest are filled by the summary)
  double pelvisY = 0.0;    // of L
  double ground = 0.0;     // the lower ankle's height, m
  std::array<double, 2> wristForward{};
  double path = 0.0;  // horizontal pelvis travel since the previous frame, m
  bool stepping = false;
  double strideSeconds = 0.0;
};

struct ExpressionCueTrack {
  std::vector<ExpressionCueFrame> frames;
  double bodyScale = 1.0;  // L, m
  double frameTime = 0.0;  // s
};

inline Result<ExpressionCueTrack> measureExpressionCueTrack(const BvhClip& clip) {
  if (clip.frameCount < 2) return makeError(ErrorCode::kValidationError, "expression cues need at least 2 frames");
  auto walk = clipWalkOf(clip);
  if (!walk) return walk.error();
  const double L = walk->track.bodyScale;
  using C = ExpressionCue;
  ExpressionCueTrack track;
  track.bodyScale = L;
  track.frameTime = clip.frameTime;
  track.frames.reserve(static_cast<std::size_t>(clip.frameCount));
  Vec3 previousPelvis(0.0);
  forEachClipFrame(clip, *walk, [&](const ClipFrame& fr) {
    const auto& r = fr.roles;
    const HeadingFrame& h = fr.heading;
    ExpressionCueFrame out;
    auto at = [&](C c) -> double& { return out.value[static_cast<std::size_t>(c)]; };
    auto local = [&](Role role) { return h.toLocal(r[index(role)]) / L; };
    auto dir = [&](const Vec3& a, const Vec3& b) { return h.toLocal(b) - h.toLocal(a); };
    const Vec3 head = walk->rig.hasSegment(ExpressionSegment::kHead)
                          ? walk->rig.endPoint(static_cast<std::size_t>(ExpressionSegment::kHead), fr.worldPos, fr.worldRot)
                          : r[index(Role::kNeck)];
    out.ground = std::min(r[index(Role::kLeftAnkle)].y, r[index(Role::kRightAnkle)].y);
    at(C::kTrunkLean) = detail::sagittalLeanDegrees(dir(r[index(Role::kPelvis)], r[index(Role::kNeck)]));
    at(C::kUpperTrunkLean) = detail::sagittalLeanDegrees(dir(r[index(Role::kChest)], r[index(Role::kNeck)]));
    at(C::kHeadLean) = detail::sagittalLeanDegrees(dir(r[index(Role::kNeck)], head));
    at(C::kHeadHeight) = head.y / L;
    out.pelvisY = r[index(Role::kPelvis)].y / L;
    const Role wrists[2] = {Role::kLeftWrist, Role::kRightWrist}, elbows[2] = {Role::kLeftElbow, Role::kRightElbow};
    const Role shoulders[2] = {Role::kLeftShoulder, Role::kRightShoulder};
    const Role hips[2] = {Role::kLeftHip, Role::kRightHip}, knees[2] = {Role::kLeftKnee, Role::kRightKnee},
               ankles[2] = {Role::kLeftAnkle, Role::kRightAnkle};
    for (int k = 0; k < 2; ++k) {
      const Vec3 w = local(wrists[k]), e = local(elbows[k]);
      at(C::kWristToPelvis) += 0.5 * glm::length(w);
      at(C::kWristLateral) += 0.5 * std::abs(w.x);
      at(C::kElbowLateral) += 0.5 * std::abs(e.x);
      at(C::kWristHeight) += 0.5 * w.y;
      at(C::kWristForward) += 0.5 * w.z;
      out.wristForward[static_cast<std::size_t>(k)] = w.z;
      at(C::kElbowFlexion) += 0.5 * degreesBetween(r[index(elbows[k])] - r[index(shoulders[k])], r[index(wrists[k])] - r[index(elbows[k])]);
      at(C::kKneeFlexion) += 0.5 * degreesBetween(r[index(knees[k])] - r[index(hips[k])], r[index(ankles[k])] - r[index(knees[k])]);
    }
    at(C::kStanceWidth) = std::abs(glm::dot(r[index(Role::kLeftAnkle)] - r[index(Role::kRightAnkle)], h.right)) / L;
    const Vec3 pelvis = r[index(Role::kPelvis)];
    if (fr.index > 0) out.path = std::hypot(pelvis.x - previousPelvis.x, pelvis.z - previousPelvis.z);
    previousPelvis = pelvis;
    out.stepping = fr.phase.stepping;
    out.strideSeconds = fr.phase.strideSeconds;
    track.frames.push_back(out);
  });
  return track;
}

// The cues of frames [first, last) of a track (at least two frames).
inline ExpressionCues summariseExpressionCues(const ExpressionCueTrack& track, std::size_t first, std::size_t last) {
  using C = ExpressionCue;
  ExpressionCues sum{};
  std::vector<double> pelvisY, wristForward[2];
  double ground = 0.0, path = 0.0, stride = 0.0;
  int n = 0;
  for (std::size_t f = first; f < last; ++f) {
    const ExpressionCueFrame& fr = track.frames[f];
    for (std::size_t i = 0; i < kExpressionCueCount; ++i) sum[i] += fr.value[i];
    ground += fr.ground;
    pelvisY.push_back(fr.pelvisY);
    wristForward[0].push_back(fr.wristForward[0]);
    wristForward[1].push_back(fr.wristForward[1]);
    if (f > first) path += fr.path;
    if (fr.stepping) {
      stride += fr.strideSeconds;
      ++n;
    }
  }
  const double frames = static_cast<double>(last - first), L = track.bodyScale;
  ExpressionCues c{};
  for (std::size_t i = 0; i < kExpressionCueCount; ++i) c[i] = sum[i] / frames;
  auto cue = [&](C k) -> double& { return c[static_cast<std::size_t>(k)]; };
  ground /= frames * L;
  cue(C::kHeadHeight) -= ground;
  double meanPelvis = 0.0;
  for (double y : pelvisY) meanPelvis += y;
  cue(C::kPelvisHeight) = meanPelvis / frames - ground;
  cue(C::kArmSwing) = 0.5 * ((detail::percentile(wristForward[0], 0.95) - detail::percentile(wristForward[0], 0.05)) +
                             (detail::percentile(wristForward[1], 0.95) - detail::percentile(wristForward[1], 0.05)));
  cue(C::kPelvisBounce) = detail::percentile(pelvisY, 0.95) - detail::percentile(pelvisY, 0.05);
  const double duration = (frames - 1.0) * track.frameTime;
  cue(C::kSpeed) = path / std::max(duration, 1e-9) / L;
  const double strideSeconds = n > 0 ? stride / n : 0.0;
  cue(C::kCadence) = strideSeconds > 0.0 ? 120.0 / strideSeconds : 0.0;
  cue(C::kStepLength) = strideSeconds > 0.0 ? cue(C::kSpeed) * strideSeconds / 2.0 : 0.0;
  return c;
}

inline Result<ExpressionCues> measureExpressionCues(const BvhClip& clip) {
  auto track = measureExpressionCueTrack(clip);
  if (!track) return track.error();
  return summariseExpressionCues(*track, 0, track->frames.size());
}

struct GapClosure {
  double mean = 0.0;        // over the cues that count
  int cues = 0;             // how many counted
  ExpressionCues perCue{};  // NaN where a cue did not count
};

// Over cues [first, last): 0, kPostureCueCount for posture; kPostureCueCount, kExpressionCueCount for tempo.
inline GapClosure gapClosure(const ExpressionCues& input, const ExpressionCues& edit, const ExpressionCues& actor, std::size_t first,
                             std::size_t last) {
  GapClosure g;
  g.perCue.fill(std::nan(""));
  double sum = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    const double threshold = kExpressionCues[i].threshold;
    const double gap = std::abs(input[i] - actor[i]);
    if (!(gap >= threshold)) continue;
    const double v = std::clamp(1.0 - std::abs(edit[i] - actor[i]) / gap, -1.0, 1.0);
    g.perCue[i] = v;
    sum += v;
    ++g.cues;
  }
  g.mean = g.cues > 0 ? sum / g.cues : 0.0;
  return g;
}

}  // namespace eemc
