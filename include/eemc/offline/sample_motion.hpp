#pragma once
// A procedurally generated neutral walk on a Bandai-Namco-named skeleton (centimetre units,
// Y up, facing +Z). It ships with the library so demos and unit tests run with no dataset; it
// is ours, written by this code, and carries no data licence.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include <eemc/bvh/bvh.hpp>

namespace eemc {

struct SampleWalkOptions {
  double seconds = 8.0;
  double frameRate = 30.0;
  double speed = 1.25;      // m/s along +Z
  double stepPeriod = 1.1;  // s per full gait cycle (two steps)
  double armSwing = 18.0;   // degrees
  double hipSwing = 24.0;   // degrees
};

namespace detail {

inline constexpr double kSampleWalkCm = 0.01;

// The skeleton's joints, built one after another (each after its parent).
class SampleJointList {
 public:
  int add(const char* name, int parent, Vec3 offsetCm, std::optional<Vec3> endCm = std::nullopt) {
    const std::vector<Channel> rootChannels = {Channel::kXposition, Channel::kYposition, Channel::kZposition,
                                               Channel::kZrotation, Channel::kXrotation, Channel::kYrotation};
    const std::vector<Channel> rot = {Channel::kZrotation, Channel::kXrotation, Channel::kYrotation};
    JointDesc d;
    d.name = name;
    d.parent = parent;
    d.restOffset = offsetCm * kSampleWalkCm;
    d.channels = parent < 0 ? rootChannels : rot;
    if (endCm) d.endSite = *endCm * kSampleWalkCm;
    joints_.push_back(d);
    return static_cast<int>(joints_.size()) - 1;
  }
  std::vector<JointDesc> take() { return std::move(joints_); }

 private:
  std::vector<JointDesc> joints_;
};

// Proportions as the Bandai-Namco actors' rig (segment lengths in cm): with the wider shoulders and
// longer arms of a first version, our classifier read this walk as Confident (PAD +0.28 +0.03 +0.50);
// with these it reads Neutral.
inline Skeleton sampleWalkSkeleton() {
  SampleJointList j;
  const int hips = j.add("Hips", -1, {0, 0, 0});
  const int spine = j.add("Spine", hips, {0, 15.7, 0});
  const int chest = j.add("Chest", spine, {0, 9, 0});
  const int neck = j.add("Neck", chest, {0, 16.4, 0});
  j.add("Head", neck, {0, 10, 0}, Vec3{0, 14, 0});
  for (int side = 0; side < 2; ++side) {  // left is +X for a character facing +Z
    const double sx = side == 0 ? 1.0 : -1.0;
    const char* names[2][4] = {{"Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L"}, {"Shoulder_R", "UpperArm_R", "LowerArm_R", "Hand_R"}};
    const int sh = j.add(names[side][0], chest, {sx * 5, 13, 0});
    const int ua = j.add(names[side][1], sh, {sx * 5.3, 0, 0});
    const int la = j.add(names[side][2], ua, {0, -24.3, 0});
    j.add(names[side][3], la, {0, -22.3, 0}, Vec3{0, -9, 0});
  }
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    const char* names[2][4] = {{"UpperLeg_L", "LowerLeg_L", "Foot_L", "Toes_L"}, {"UpperLeg_R", "LowerLeg_R", "Foot_R", "Toes_R"}};
    const int ul = j.add(names[side][0], hips, {sx * 6.5, -2.2, 0});
    const int ll = j.add(names[side][1], ul, {0, -42, 0});
    const int ft = j.add(names[side][2], ll, {0, -40, 0});
    j.add(names[side][3], ft, {0, -7, 13}, Vec3{0, 0, 6});
  }
  return Skeleton::create(j.take()).value();
}

// Sets one joint's rotation channels (degrees) in a frame's values.
inline void setSampleRotation(const Skeleton& s, double* frame, const char* joint, double zDeg, double xDeg, double yDeg) {
  double* v = frame + s.channelOffset(s.findJoint(joint)) + (std::string_view(joint) == "Hips" ? 3 : 0);
  v[0] = zDeg;
  v[1] = xDeg;
  v[2] = yDeg;
}

// One frame of the walk at time t (seconds).
inline void writeSampleWalkFrame(const Skeleton& s, double* v, double t, const SampleWalkOptions& o) {
  const double ph = 2.0 * kPi * t / o.stepPeriod;
  // Root: forward progress, a bob at twice the step frequency, a little sway and yaw.
  v[0] = 1.8 * std::sin(ph);
  v[1] = 90.0 + 1.6 * std::cos(2.0 * ph);
  v[2] = o.speed * t / kSampleWalkCm;
  setSampleRotation(s, v, "Hips", 1.5 * std::sin(ph), 3.0, 4.0 * std::sin(ph));
  setSampleRotation(s, v, "Spine", 0.0, -2.0, -2.0 * std::sin(ph));
  setSampleRotation(s, v, "Chest", -1.0 * std::sin(ph), -1.0, -3.0 * std::sin(ph));
  setSampleRotation(s, v, "Neck", 0.0, 2.0, 1.0 * std::sin(ph));
  for (int side = 0; side < 2; ++side) {
    const double p = ph + (side == 0 ? 0.0 : kPi);
    const double sx = side == 0 ? 1.0 : -1.0;
    // Negative X rotation swings a downward limb forward (+Z).
    const double hip = -o.hipSwing * std::sin(p);
    const double knee = 5.0 + 50.0 * std::pow(std::max(0.0, std::cos(p - 0.35)), 2.0);
    const double ankle = -0.4 * hip - 0.35 * knee + 4.0;
    setSampleRotation(s, v, side == 0 ? "UpperLeg_L" : "UpperLeg_R", sx * 2.0, hip, 0.0);
    setSampleRotation(s, v, side == 0 ? "LowerLeg_L" : "LowerLeg_R", 0.0, knee, 0.0);
    setSampleRotation(s, v, side == 0 ? "Foot_L" : "Foot_R", 0.0, ankle, 0.0);
    setSampleRotation(s, v, side == 0 ? "UpperArm_L" : "UpperArm_R", sx * 8.0, o.armSwing * std::sin(p), 0.0);
    setSampleRotation(s, v, side == 0 ? "LowerArm_L" : "LowerArm_R", 0.0, -12.0 - 6.0 * std::max(0.0, -std::sin(p)), 0.0);
  }
}

}  // namespace detail

inline BvhClip makeSampleWalk(const SampleWalkOptions& o = {}) {
  BvhClip clip;
  clip.skeleton = detail::sampleWalkSkeleton();
  clip.frameTime = 1.0 / o.frameRate;
  clip.frameCount = static_cast<int>(std::lround(o.seconds * o.frameRate)) + 1;
  clip.metresPerFileUnit = detail::kSampleWalkCm;
  const Skeleton& s = clip.skeleton;
  clip.values.assign(static_cast<std::size_t>(clip.frameCount) * static_cast<std::size_t>(s.channelCount()), 0.0);
  for (int f = 0; f < clip.frameCount; ++f) detail::writeSampleWalkFrame(s, clip.frame(f), f * clip.frameTime, o);
  return clip;
}

}  // namespace eemc
