#pragma once
// Measures of an edited clip against its input: the artifacts an animator sees (hands in the body,
// joints that pop, limbs bending the wrong way, sliding or sunken feet, a changed root path, stretched
// bones). Everything is computed from the two clips alone, in the canonical frame, on any rig: limb
// bend directions are compared in the limb's own upper-segment frame, against the input's, never
// against a fixed axis. Offline analysis: these functions allocate.
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/ik/body_keep_out.hpp>
#include <eemc/offline/role_track.hpp>

namespace eemc {

// Mean horizontal speed (m/s) of the ankles while in ground contact: within 3 cm of the ankle's
// lowest height in the clip and moving up or down slower than 0.3 m/s. Both ankles pooled.
inline double footSkating(const RoleTrack& t) {
  double sum = 0.0;
  int n = 0;
  for (Role ankle : {Role::kLeftAnkle, Role::kRightAnkle}) {
    double lowest = 1e9;
    for (const auto& f : t.frames) lowest = std::min(lowest, f[index(ankle)].y);
    for (std::size_t i = 1; i < t.frames.size(); ++i) {
      const Vec3 a = t.frames[i - 1][index(ankle)], b = t.frames[i][index(ankle)];
      if (b.y > lowest + 0.03 || std::abs(b.y - a.y) / t.frameTime > 0.3) continue;
      sum += std::hypot(b.x - a.x, b.z - a.z) / t.frameTime;
      ++n;
    }
  }
  return n ? sum / n : 0.0;
}

// How high the feet lift (m): per ankle, the spread of its height between the 5th and 95th
// percentile of the clip's frames, averaged over both ankles. A walk whose feet never leave the floor
// scores about 0 however long its steps.
inline double footClearance(const RoleTrack& t) {
  if (t.frames.empty()) return 0.0;
  double sum = 0.0;
  std::vector<double> h(t.frames.size());
  for (Role ankle : {Role::kLeftAnkle, Role::kRightAnkle}) {
    for (std::size_t i = 0; i < t.frames.size(); ++i) h[i] = t.frames[i][index(ankle)].y;
    std::sort(h.begin(), h.end());
    const auto at = [&](double q) { return h[static_cast<std::size_t>(std::lround(q * double(h.size() - 1)))]; };
    sum += at(0.95) - at(0.05);
  }
  return 0.5 * sum;
}

// Largest horizontal distance (m) between the two tracks' pelvis positions on the same frame.
inline double maxRootPathDeviation(const RoleTrack& a, const RoleTrack& b) {
  double m = 0.0;
  const std::size_t n = std::min(a.frames.size(), b.frames.size());
  for (std::size_t f = 0; f < n; ++f) {
    const Vec3 d = b.frames[f][index(Role::kPelvis)] - a.frames[f][index(Role::kPelvis)];
    m = std::max(m, std::hypot(d.x, d.z));
  }
  return m;
}

// Every joint's world position (canonical) and world and local rotation (native) on every frame.
struct ClipKinematics {
  std::vector<std::vector<Vec3>> positions;
  std::vector<std::vector<Quat>> worldRotations, localRotations;
};

inline ClipKinematics clipKinematics(const BvhClip& clip) {
  const Skeleton& s = clip.skeleton;
  const CanonicalFrame frame = s.canonicalFrame();
  ClipKinematics k;
  k.positions.resize(static_cast<std::size_t>(clip.frameCount));
  k.worldRotations.resize(k.positions.size());
  k.localRotations.resize(k.positions.size());
  Pose pose(s.jointCount());
  for (int f = 0; f < clip.frameCount; ++f) {
    const auto i = static_cast<std::size_t>(f);
    clip.poseInto(f, pose);
    k.positions[i].resize(static_cast<std::size_t>(s.jointCount()));
    k.worldRotations[i].resize(k.positions[i].size());
    forwardKinematics(s, pose, k.positions[i], k.worldRotations[i]);
    for (Vec3& p : k.positions[i]) p = frame.toCanonical(p);
    k.localRotations[i] = pose.rotations;
  }
  return k;
}

struct ArtifactMeasures {
  int frames = 0;
  // Frames with a wrist more than 2 mm inside the torso's or the thighs' keep-out volume
  // (body_keep_out.hpp) and deeper than the input's wrist on that frame; and the input's own frames inside.
  double handsInBody = 0.0, handsInBodyInput = 0.0;  // fractions of frames
  // Largest one-frame change of any joint's local rotation (degrees), edit and input; and the largest
  // excess of one joint's largest change over the same joint's in the input.
  double maxTurn = 0.0, maxTurnInput = 0.0, maxTurnExcess = 0.0;
  // Limb-frames (knees, elbows) bent more than 10 degrees toward the side opposite the input's bend,
  // measured in the upper segment's frame; the input's bend direction on frames where it is straight
  // is its clip mean.
  int reversedKnees = 0, reversedElbows = 0;
  // Fractions of limb-frames (bent more than 10 degrees) whose bend plane turns more than 45 degrees
  // off the limb's hinge: the input's mean bend axis in the upper segment's frame, where a knee's or an
  // elbow's hinge is fixed. Edit and input (the input against its own mean).
  double offHingeKnees = 0.0, offHingeElbows = 0.0, offHingeKneesInput = 0.0, offHingeElbowsInput = 0.0;
  double footSlide = 0.0, footSlideInput = 0.0;  // footSkating(), m/s
  // Mean distance (m) along the walking direction between edited and input ankles on frames where the
  // input foot is in contact (a planted foot put somewhere else).
  double plantedShift = 0.0;
  // Frames whose lowest foot point (ankle and every joint below it) is more than 1 cm below the ground
  // (the input's median lowest foot point).
  double feetBelowGround = 0.0, feetBelowGroundInput = 0.0;
  double rootPath = 0.0;     // m, maxRootPathDeviation()
  double boneStretch = 0.0;  // m, largest change of any joint's distance to its parent
};

namespace detail {

inline double turnDegrees(const Quat& a, const Quat& b) {
  const double d = std::abs(a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z);
  return radToDeg(2.0 * std::acos(std::min(1.0, d)));
}

inline bool isBelow(const Skeleton& s, int j, int ancestor) {
  for (int k = j; k >= 0; k = s.parent(k))
    if (k == ancestor) return true;
  return false;
}

// An input clip and its edit, as every artifact measure reads them.
struct ArtifactPair {
  const Skeleton& s;
  const RoleTrack &inTrack, &edTrack;
  const ClipKinematics &in, &ed;
  double L;  // the input's body scale
  std::size_t frames;
};

inline std::array<KeepOutVolume, 2> bodyVolumesOf(const PerRole<Vec3>& p, double L) {
  return bodyKeepOutVolumes(p[index(Role::kPelvis)], p[index(Role::kNeck)], p[index(Role::kLeftHip)], p[index(Role::kRightHip)],
                            p[index(Role::kLeftKnee)], p[index(Role::kRightKnee)], L);
}

// Hands in the body.
inline void measureHandsInBody(const ArtifactPair& c, ArtifactMeasures& m) {
  int inside = 0, insideInput = 0;
  for (std::size_t f = 0; f < c.frames; ++f) {
    const auto vi = bodyVolumesOf(c.inTrack.frames[f], c.L), ve = bodyVolumesOf(c.edTrack.frames[f], c.L);
    bool editIn = false, inputIn = false;
    for (Role wrist : {Role::kLeftWrist, Role::kRightWrist})
      for (std::size_t v = 0; v < 2; ++v) {
        const double di = distanceToCore(c.inTrack.frames[f][index(wrist)], vi[v]);
        const double de = distanceToCore(c.edTrack.frames[f][index(wrist)], ve[v]);
        inputIn |= di < vi[v].radius;
        editIn |= de < ve[v].radius - 2e-3 && de < di - 2e-3;
      }
    inside += editIn;
    insideInput += inputIn;
  }
  m.handsInBody = static_cast<double>(inside) / static_cast<double>(c.frames);
  m.handsInBodyInput = static_cast<double>(insideInput) / static_cast<double>(c.frames);
}

// Turns per frame.
inline void measureTurns(const ArtifactPair& c, ArtifactMeasures& m) {
  const auto n = static_cast<std::size_t>(c.s.jointCount());
  std::vector<double> jointMax(n, 0.0), jointMaxInput(n, 0.0);
  for (std::size_t f = 1; f < c.frames; ++f)
    for (std::size_t j = 0; j < n; ++j) {
      jointMax[j] = std::max(jointMax[j], turnDegrees(c.ed.localRotations[f - 1][j], c.ed.localRotations[f][j]));
      jointMaxInput[j] = std::max(jointMaxInput[j], turnDegrees(c.in.localRotations[f - 1][j], c.in.localRotations[f][j]));
    }
  for (std::size_t j = 0; j < n; ++j) {
    m.maxTurn = std::max(m.maxTurn, jointMax[j]);
    m.maxTurnInput = std::max(m.maxTurnInput, jointMaxInput[j]);
    m.maxTurnExcess = std::max(m.maxTurnExcess, jointMax[j] - jointMaxInput[j]);
  }
}

struct LimbJoints {
  std::size_t upper, middle, end;  // hip, knee, ankle or shoulder, elbow, wrist
};
struct LimbBend {
  Vec3 normal{0.0};  // unit, in the upper segment's frame (native); 0 where the limb is straight
  double flexion = 0.0;
};

inline LimbBend limbBend(const ClipKinematics& k, std::size_t f, const LimbJoints& limb, const CanonicalFrame& frame) {
  LimbBend bend;
  const Vec3 u = k.positions[f][limb.middle] - k.positions[f][limb.upper], v = k.positions[f][limb.end] - k.positions[f][limb.middle];
  const double nu = glm::length(u), nv = glm::length(v);
  bend.flexion = nu > 1e-12 && nv > 1e-12 ? std::acos(std::clamp(glm::dot(u, v) / (nu * nv), -1.0, 1.0)) : 0.0;
  const Vec3 normal = glm::cross(u, v);
  const double len = glm::length(normal);
  bend.normal = len > 1e-12 ? Vec3(glm::conjugate(k.worldRotations[f][limb.upper]) * frame.directionFromCanonical(normal / len)) : Vec3(0.0);
  return bend;
}

inline constexpr double kOffHingeCosine = 0.70710678118654752;  // cos 45 degrees

// Limbs bending the wrong way or off their hinge, in the upper segment's own frame.
inline void countReversedLimbs(const ArtifactPair& c, ArtifactMeasures& m) {
  const CanonicalFrame frame = c.s.canonicalFrame();
  const Role limbs[4][3] = {{Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle},
                            {Role::kRightHip, Role::kRightKnee, Role::kRightAnkle},
                            {Role::kLeftShoulder, Role::kLeftElbow, Role::kLeftWrist},
                            {Role::kRightShoulder, Role::kRightElbow, Role::kRightWrist}};
  const double bentEnough = degToRad(10.0);
  for (int l = 0; l < 4; ++l) {
    const LimbJoints limb{static_cast<std::size_t>(c.s.roleJoint(limbs[l][0])), static_cast<std::size_t>(c.s.roleJoint(limbs[l][1])),
                          static_cast<std::size_t>(c.s.roleJoint(limbs[l][2]))};
    Vec3 mean(0.0);
    for (std::size_t f = 0; f < c.frames; ++f) {
      const LimbBend b = limbBend(c.in, f, limb, frame);
      if (b.flexion > bentEnough) mean += b.normal;
    }
    const double meanLength = glm::length(mean);
    const Vec3 hinge = meanLength > 1e-12 ? mean / meanLength : Vec3(0.0);
    const double perLimbFrame = c.frames > 0 ? 1.0 / (2.0 * static_cast<double>(c.frames)) : 0.0;
    double& offEdit = l < 2 ? m.offHingeKnees : m.offHingeElbows;
    double& offInput = l < 2 ? m.offHingeKneesInput : m.offHingeElbowsInput;
    for (std::size_t f = 0; f < c.frames; ++f) {
      const LimbBend bi = limbBend(c.in, f, limb, frame), be = limbBend(c.ed, f, limb, frame);
      const Vec3 reference = bi.flexion > bentEnough ? bi.normal : mean;
      if (be.flexion > bentEnough && glm::dot(be.normal, reference) < 0.0) ++(l < 2 ? m.reversedKnees : m.reversedElbows);
      if (meanLength > 1e-12) {
        if (be.flexion > bentEnough && glm::dot(be.normal, hinge) < kOffHingeCosine) offEdit += perLimbFrame;
        if (bi.flexion > bentEnough && glm::dot(bi.normal, hinge) < kOffHingeCosine) offInput += perLimbFrame;
      }
    }
  }
}

// Planted feet put elsewhere along the walk: contact as footSkating() detects it, on the input.
inline double plantedShift(const ArtifactPair& c) {
  double sum = 0.0;
  int count = 0;
  for (Role ankle : {Role::kLeftAnkle, Role::kRightAnkle}) {
    double lowest = 1e9;
    for (const auto& f : c.inTrack.frames) lowest = std::min(lowest, f[index(ankle)].y);
    for (std::size_t f = 1; f < c.frames; ++f) {
      const Vec3 a = c.inTrack.frames[f - 1][index(ankle)], b = c.inTrack.frames[f][index(ankle)];
      if (b.y > lowest + 0.03 || std::abs(b.y - a.y) / c.inTrack.frameTime > 0.3) continue;
      const HeadingFrame h = headingFrameOf(c.inTrack.frames[f]);
      sum += std::abs(glm::dot(c.edTrack.frames[f][index(ankle)] - b, h.forward));
      ++count;
    }
  }
  return count ? sum / count : 0.0;
}

inline double lowestFootPoint(const ClipKinematics& k, std::size_t f, const std::vector<std::size_t>& footPoints) {
  double y = 1e9;
  for (std::size_t j : footPoints) y = std::min(y, k.positions[f][j].y);
  return y;
}

// Feet under the ground.
inline void measureFeetBelowGround(const ArtifactPair& c, ArtifactMeasures& m) {
  const Skeleton& s = c.s;
  std::vector<std::size_t> footPoints;
  for (int j = 0; j < s.jointCount(); ++j)
    if (isBelow(s, j, s.roleJoint(Role::kLeftAnkle)) || isBelow(s, j, s.roleJoint(Role::kRightAnkle)))
      footPoints.push_back(static_cast<std::size_t>(j));
  std::vector<double> lows(c.frames);
  for (std::size_t f = 0; f < c.frames; ++f) lows[f] = lowestFootPoint(c.in, f, footPoints);
  std::vector<double> sorted = lows;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(c.frames / 2), sorted.end());
  const double ground = sorted[c.frames / 2] - 0.01 * c.L / 0.8;
  int below = 0, belowInput = 0;
  for (std::size_t f = 0; f < c.frames; ++f) {
    below += lowestFootPoint(c.ed, f, footPoints) < ground;
    belowInput += lows[f] < ground;
  }
  m.feetBelowGround = static_cast<double>(below) / static_cast<double>(c.frames);
  m.feetBelowGroundInput = static_cast<double>(belowInput) / static_cast<double>(c.frames);
}

// Bone lengths.
inline double boneStretch(const ArtifactPair& c) {
  const Skeleton& s = c.s;
  double stretch = 0.0;
  for (std::size_t f = 0; f < c.frames; ++f)
    for (int j = 1; j < s.jointCount(); ++j) {
      if (j == s.roleJoint(Role::kPelvis)) continue;  // the pelvis' offset is edited on purpose (height)
      const auto p = static_cast<std::size_t>(s.parent(j)), k = static_cast<std::size_t>(j);
      const double li = glm::length(c.in.positions[f][k] - c.in.positions[f][p]), le = glm::length(c.ed.positions[f][k] - c.ed.positions[f][p]);
      stretch = std::max(stretch, std::abs(le - li));
    }
  return stretch;
}

}  // namespace detail

// input and edit: the same skeleton and frame count (an edit of input). Fails on anything else.
inline Result<ArtifactMeasures> measureArtifacts(const BvhClip& input, const BvhClip& edit) {
  const Skeleton& s = input.skeleton;
  if (edit.skeleton.jointCount() != s.jointCount() || edit.frameCount != input.frameCount)
    return makeError(ErrorCode::kInvalidArgument, "measureArtifacts: the edit must have the input's skeleton and frame count");
  if (!s.hasRoles()) return makeError(ErrorCode::kNotFound, s.roleMappingError());
  auto inTrack = roleTrackOf(input);
  if (!inTrack) return inTrack.error();
  auto edTrack = roleTrackOf(edit);
  if (!edTrack) return edTrack.error();
  const ClipKinematics in = clipKinematics(input), ed = clipKinematics(edit);
  const detail::ArtifactPair pair{s, *inTrack, *edTrack, in, ed, inTrack->bodyScale, in.positions.size()};
  ArtifactMeasures m;
  m.frames = static_cast<int>(pair.frames);
  if (pair.frames == 0) return m;
  detail::measureHandsInBody(pair, m);
  detail::measureTurns(pair, m);
  detail::countReversedLimbs(pair, m);
  m.footSlide = footSkating(*edTrack);
  m.footSlideInput = footSkating(*inTrack);
  m.rootPath = maxRootPathDeviation(*inTrack, *edTrack);
  m.plantedShift = detail::plantedShift(pair);
  detail::measureFeetBelowGround(pair, m);
  m.boneStretch = detail::boneStretch(pair);
  return m;
}

}  // namespace eemc
