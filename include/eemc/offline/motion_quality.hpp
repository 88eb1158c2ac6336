#pragma once
// Measures of an edited clip against its input: the artifacts an animator sees (hands in the body,
// joints that pop, limbs bending the wrong way, sliding or sunken feet, a changed root path, stretched
// bones). Everything is computed from the two clips alone, in the canonical frame, on any rig: limb
// bend directions are compared in the limb's own upper-segment frame, against the input's, never
// against a fixed axis. Offline analysis: these functions allocate.
#include <algorithm>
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
  const double L = inTrack->bodyScale;
  const std::size_t frames = in.positions.size();
  ArtifactMeasures m;
  m.frames = static_cast<int>(frames);
  if (frames == 0) return m;
  auto role = [&](Role r) { return static_cast<std::size_t>(s.roleJoint(r)); };

  // Hands in the body.
  int inside = 0, insideInput = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    auto volumes = [&](const PerRole<Vec3>& p) {
      return bodyKeepOutVolumes(p[index(Role::kPelvis)], p[index(Role::kNeck)], p[index(Role::kLeftHip)], p[index(Role::kRightHip)],
                                p[index(Role::kLeftKnee)], p[index(Role::kRightKnee)], L);
    };
    const auto vi = volumes(inTrack->frames[f]), ve = volumes(edTrack->frames[f]);
    bool editIn = false, inputIn = false;
    for (Role wrist : {Role::kLeftWrist, Role::kRightWrist})
      for (std::size_t c = 0; c < 2; ++c) {
        const double di = distanceToCore(inTrack->frames[f][index(wrist)], vi[c]);
        const double de = distanceToCore(edTrack->frames[f][index(wrist)], ve[c]);
        inputIn |= di < vi[c].radius;
        editIn |= de < ve[c].radius - 2e-3 && de < di - 2e-3;
      }
    inside += editIn;
    insideInput += inputIn;
  }
  m.handsInBody = static_cast<double>(inside) / static_cast<double>(frames);
  m.handsInBodyInput = static_cast<double>(insideInput) / static_cast<double>(frames);

  // Turns per frame.
  const auto n = static_cast<std::size_t>(s.jointCount());
  std::vector<double> jointMax(n, 0.0), jointMaxInput(n, 0.0);
  for (std::size_t f = 1; f < frames; ++f)
    for (std::size_t j = 0; j < n; ++j) {
      jointMax[j] = std::max(jointMax[j], detail::turnDegrees(ed.localRotations[f - 1][j], ed.localRotations[f][j]));
      jointMaxInput[j] = std::max(jointMaxInput[j], detail::turnDegrees(in.localRotations[f - 1][j], in.localRotations[f][j]));
    }
  for (std::size_t j = 0; j < n; ++j) {
    m.maxTurn = std::max(m.maxTurn, jointMax[j]);
    m.maxTurnInput = std::max(m.maxTurnInput, jointMaxInput[j]);
    m.maxTurnExcess = std::max(m.maxTurnExcess, jointMax[j] - jointMaxInput[j]);
  }

  // Limbs bending the wrong way, in the upper segment's own frame.
  const CanonicalFrame frame = s.canonicalFrame();
  const Role limbs[4][3] = {{Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle},
                            {Role::kRightHip, Role::kRightKnee, Role::kRightAnkle},
                            {Role::kLeftShoulder, Role::kLeftElbow, Role::kLeftWrist},
                            {Role::kRightShoulder, Role::kRightElbow, Role::kRightWrist}};
  const double bentEnough = degToRad(10.0);
  for (int l = 0; l < 4; ++l) {
    const std::size_t a = role(limbs[l][0]), b = role(limbs[l][1]), c = role(limbs[l][2]);
    auto bend = [&](const ClipKinematics& k, std::size_t f, double& flexion) {
      const Vec3 u = k.positions[f][b] - k.positions[f][a], v = k.positions[f][c] - k.positions[f][b];
      const double nu = glm::length(u), nv = glm::length(v);
      flexion = nu > 1e-12 && nv > 1e-12 ? std::acos(std::clamp(glm::dot(u, v) / (nu * nv), -1.0, 1.0)) : 0.0;
      const Vec3 normal = glm::cross(u, v);
      const double len = glm::length(normal);
      return len > 1e-12 ? Vec3(glm::conjugate(k.worldRotations[f][a]) * frame.directionFromCanonical(normal / len)) : Vec3(0.0);
    };
    Vec3 mean(0.0);
    for (std::size_t f = 0; f < frames; ++f) {
      double flex = 0.0;
      const Vec3 nrm = bend(in, f, flex);
      if (flex > bentEnough) mean += nrm;
    }
    for (std::size_t f = 0; f < frames; ++f) {
      double flexIn = 0.0, flexEd = 0.0;
      const Vec3 ni = bend(in, f, flexIn), ne = bend(ed, f, flexEd);
      const Vec3 reference = flexIn > bentEnough ? ni : mean;
      if (flexEd > bentEnough && glm::dot(ne, reference) < 0.0) ++(l < 2 ? m.reversedKnees : m.reversedElbows);
    }
  }

  m.footSlide = footSkating(*edTrack);
  m.footSlideInput = footSkating(*inTrack);
  m.rootPath = maxRootPathDeviation(*inTrack, *edTrack);

  // Planted feet put elsewhere along the walk: contact as footSkating() detects it, on the input.
  {
    double sum = 0.0;
    int count = 0;
    for (Role ankle : {Role::kLeftAnkle, Role::kRightAnkle}) {
      double lowest = 1e9;
      for (const auto& f : inTrack->frames) lowest = std::min(lowest, f[index(ankle)].y);
      for (std::size_t f = 1; f < frames; ++f) {
        const Vec3 a = inTrack->frames[f - 1][index(ankle)], b = inTrack->frames[f][index(ankle)];
        if (b.y > lowest + 0.03 || std::abs(b.y - a.y) / inTrack->frameTime > 0.3) continue;
        const HeadingFrame h = headingFrameOf(inTrack->frames[f]);
        sum += std::abs(glm::dot(edTrack->frames[f][index(ankle)] - b, h.forward));
        ++count;
      }
    }
    m.plantedShift = count ? sum / count : 0.0;
  }

  // Feet under the ground.
  {
    std::vector<std::size_t> footPoints;
    for (int j = 0; j < s.jointCount(); ++j)
      if (detail::isBelow(s, j, s.roleJoint(Role::kLeftAnkle)) || detail::isBelow(s, j, s.roleJoint(Role::kRightAnkle)))
        footPoints.push_back(static_cast<std::size_t>(j));
    auto lowest = [&](const ClipKinematics& k, std::size_t f) {
      double y = 1e9;
      for (std::size_t j : footPoints) y = std::min(y, k.positions[f][j].y);
      return y;
    };
    std::vector<double> lows(frames);
    for (std::size_t f = 0; f < frames; ++f) lows[f] = lowest(in, f);
    std::vector<double> sorted = lows;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(frames / 2), sorted.end());
    const double ground = sorted[frames / 2] - 0.01 * L / 0.8;
    int below = 0, belowInput = 0;
    for (std::size_t f = 0; f < frames; ++f) {
      below += lowest(ed, f) < ground;
      belowInput += lows[f] < ground;
    }
    m.feetBelowGround = static_cast<double>(below) / static_cast<double>(frames);
    m.feetBelowGroundInput = static_cast<double>(belowInput) / static_cast<double>(frames);
  }

  // Bone lengths.
  for (std::size_t f = 0; f < frames; ++f)
    for (int j = 1; j < s.jointCount(); ++j) {
      if (j == s.roleJoint(Role::kPelvis)) continue;  // the pelvis' offset is edited on purpose (height)
      const auto p = static_cast<std::size_t>(s.parent(j)), k = static_cast<std::size_t>(j);
      const double li = glm::length(in.positions[f][k] - in.positions[f][p]), le = glm::length(ed.positions[f][k] - ed.positions[f][p]);
      m.boneStretch = std::max(m.boneStretch, std::abs(le - li));
    }
  return m;
}

}  // namespace eemc
