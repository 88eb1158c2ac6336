#pragma once
// A Bandai-Namco clip on a CMU-style rig, to check the library on rigs unlike the actors': CMU joint
// names, CMU's unit (1/0.45 inch, the ASF/AMC unit most freely available mocap keeps) and the neck
// joint moved onto the chest, a zero-length chest-to-neck bone as in CMU's BVH conversions. The head
// keeps its rest place (its offset takes the neck's); in motion it moves by the neck's turn of the
// removed bone, a few millimetres. Rotation channels are kept as they are.
#include <array>
#include <string>
#include <utility>
#include <vector>

#include <eemc/bvh/bvh.hpp>
#include <eemc/core/result.hpp>

namespace eemc::tools {

// Bandai-Namco names -> CMU names (CMU has no chest: Spine1 plays it); others keep their names.
inline std::string cmuJointName(const std::string& bandai) {
  static const std::pair<const char*, const char*> map[] = {
      {"Chest", "Spine1"},        {"Shoulder_L", "LeftShoulder"},  {"UpperArm_L", "LeftArm"},  {"LowerArm_L", "LeftForeArm"},
      {"Hand_L", "LeftHand"},     {"Shoulder_R", "RightShoulder"}, {"UpperArm_R", "RightArm"}, {"LowerArm_R", "RightForeArm"},
      {"Hand_R", "RightHand"},    {"UpperLeg_L", "LeftUpLeg"},     {"LowerLeg_L", "LeftLeg"},  {"Foot_L", "LeftFoot"},
      {"Toes_L", "LeftToeBase"},  {"UpperLeg_R", "RightUpLeg"},    {"LowerLeg_R", "RightLeg"}, {"Foot_R", "RightFoot"},
      {"Toes_R", "RightToeBase"}, {"joint_Root", "Reference"}};
  for (const auto& [from, to] : map)
    if (bandai == from) return to;
  return bandai;
}

namespace detail {
// Where joint j's position channels sit in a frame's values, per axis (-1: no such channel).
inline std::array<int, 3> positionChannels(const Skeleton& s, int j) {
  std::array<int, 3> at{-1, -1, -1};
  const auto channels = s.channels(j);
  for (std::size_t c = 0; c < channels.size(); ++c)
    if (channels[c] <= Channel::kZposition) at[static_cast<std::size_t>(channels[c])] = s.channelOffset(j) + static_cast<int>(c);
  return at;
}
}  // namespace detail

// The clip on the CMU-style rig. Needs a joint named "Neck" whose parent is "Chest" (the Bandai-Namco
// skeletons); says which is missing otherwise. A neck with position channels (the Bandai-Namco clips
// have them on every joint) hands each frame's translation to its children the same way, so they need
// position channels too.
inline Result<BvhClip> cmuStyleClip(const BvhClip& clip) {
  const Skeleton& s = clip.skeleton;
  int neck = -1;
  for (int j = 0; j < s.jointCount(); ++j)
    if (s.jointName(j) == "Neck") neck = j;
  if (neck < 0 || s.parent(neck) < 0 || s.jointName(s.parent(neck)) != "Chest")
    return makeError(ErrorCode::kInvalidArgument, "cmu-style: needs a joint \"Neck\" under \"Chest\" (a Bandai-Namco skeleton)");
  std::vector<JointDesc> joints;
  for (int j = 0; j < s.jointCount(); ++j) joints.push_back(s.joint(j));
  const Vec3 neckOffset = joints[static_cast<std::size_t>(neck)].restOffset;
  joints[static_cast<std::size_t>(neck)].restOffset = Vec3(0.0);
  std::vector<int> children;
  for (int j = 0; j < s.jointCount(); ++j)
    if (s.parent(j) == neck) {
      joints[static_cast<std::size_t>(j)].restOffset += neckOffset;
      children.push_back(j);
    }
  for (JointDesc& d : joints) d.name = cmuJointName(d.name);
  auto skeleton = Skeleton::create(std::move(joints), s.canonicalFrame());
  if (!skeleton) return skeleton.error();
  BvhClip out = clip;
  const auto neckAt = detail::positionChannels(s, neck);
  std::vector<std::array<int, 3>> childAt;
  for (int child : children) childAt.push_back(detail::positionChannels(s, child));
  for (std::size_t axis = 0; axis < 3; ++axis) {
    if (neckAt[axis] < 0) continue;
    for (std::size_t c = 0; c < children.size(); ++c)
      if (childAt[c][axis] < 0)
        return makeError(ErrorCode::kInvalidArgument,
                         "cmu-style: the neck has position channels but its child \"" + s.jointName(children[c]) + "\" has not all of them");
    const auto n = static_cast<std::size_t>(neckAt[axis]);
    for (int f = 0; f < clip.frameCount; ++f) {
      double* v = out.frame(f);
      for (const auto& at : childAt) v[static_cast<std::size_t>(at[axis])] += v[n];
      v[n] = 0.0;
    }
  }
  out.skeleton = std::move(skeleton).value();
  out.setFileUnits(kCmuMetresPerUnit);
  return out;
}

}  // namespace eemc::tools
