// Compiled (not run) by the strict_warnings_* tests with an engine's strict flags and -Werror: the
// umbrella header, and controllers on the bundled skeleton and on a left-handed Z-up engine rig with its
// own storage, so every template a game instantiates is compiled too, and the pack reader's body.
#define EEMC_MODEL_PACK_IMPLEMENTATION
#include <array>
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include <eemc/eemc.hpp>

namespace game {

// An engine's local transform: float, the quaternion (x, y, z, w), a scale beside it.
struct Transform {
  std::array<float, 4> rotation{0, 0, 0, 1};
  std::array<float, 3> translation{};
  std::array<float, 3> scale{1, 1, 1};
};

// An engine's skeleton: bones in its own arrays, Z up, centimetres, left-handed.
struct Rig {
  struct Bone {
    int parent;
    std::array<float, 3> bind;
  };
  std::vector<Bone> bones;
  std::array<int, eemc::kRoleCount> roles{};
};

}  // namespace game

template <>
struct eemc::SkeletonTraits<game::Rig> {
  static int jointCount(const game::Rig& r) { return static_cast<int>(r.bones.size()); }
  static int parent(const game::Rig& r, int j) { return r.bones[static_cast<std::size_t>(j)].parent; }
  static Vec3 restOffset(const game::Rig& r, int j) {
    const auto& b = r.bones[static_cast<std::size_t>(j)].bind;
    return {b[0], b[1], b[2]};
  }
  static Quat restRotation(const game::Rig&, int) { return Quat(1, 0, 0, 0); }
  static int roleJoint(const game::Rig& r, Role role) { return r.roles[index(role)]; }
  static Axis upAxis(const game::Rig&) { return Axis::kZ; }
  static double metresPerUnit(const game::Rig&) { return 0.01; }
  static Handedness handedness(const game::Rig&) { return Handedness::kLeft; }
  using LocalTransform = game::Transform;
  static Vec3 localTranslation(const game::Transform& t) { return {t.translation[0], t.translation[1], t.translation[2]}; }
  static Quat localRotation(const game::Transform& t) { return Quat(t.rotation[3], t.rotation[0], t.rotation[1], t.rotation[2]); }
  static void setLocal(game::Transform& t, const Vec3& p, const Quat& q) {
    t.translation = {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)};
    t.rotation = {static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(q.z), static_cast<float>(q.w)};
  }
};

template <class S>
int run(const S& skeleton, std::shared_ptr<const eemc::ModelBundle> models, int frames) {
  auto ctl = eemc::EmotionController<S>::create(skeleton, std::move(models));
  if (!ctl) return 1;
  const int n = eemc::SkeletonTraits<S>::jointCount(skeleton);
  const eemc::Pose rest = eemc::restPose(skeleton);
  eemc::Pose out(n);
  if (!ctl->setTargetPAD(-0.6f, -0.4f, -0.3f)) return 1;
  for (int f = 0; f < frames; ++f)
    if (!ctl->update(rest, 1.0 / 60.0, out)) return 1;
  // A batch of one, as a job system's worker runs a crowd (crowd_update.hpp).
  std::vector<eemc::Vec3> outT(static_cast<std::size_t>(n));
  std::vector<eemc::Quat> outR(static_cast<std::size_t>(n));
  std::array<eemc::CrowdMember<S>, 1> batch{{{&*ctl, rest.translations, rest.rotations, outT, outR, {}}}};
  if (eemc::updateCrowd(std::span<eemc::CrowdMember<S>>(batch), 1.0 / 60.0).failed != 0) return 1;
  if (!ctl->setIkIterationLimit(1)) return 1;
  // Saved and restored, as a game's save file or rollback does.
  std::vector<std::byte> state(ctl->stateSize());
  if (!ctl->saveState(state) || !ctl->restoreState(state)) return 1;
  // The engine's own transforms, a per-joint mask and the delta output, where the traits declare them.
  if constexpr (eemc::DeclaresLocalTransform<S>) {
    std::vector<game::Transform> pose(static_cast<std::size_t>(n)), shown(static_cast<std::size_t>(n));
    std::vector<float> weights(static_cast<std::size_t>(n), 0.5f);
    if (!ctl->setJointWeights(weights) || !ctl->setPoseOutput(eemc::PoseOutput::kDelta)) return 1;
    if (!ctl->update(pose, 1.0 / 60.0, shown)) return 1;
  }
  const eemc::Classification c = ctl->classify();
  const eemc::TempoSuggestion& tempo = ctl->suggestedTempo();
  const double root = ctl->rootMotionScale(true) + ctl->rootDisplacement(false).x;
  return c.keyframes >= 0 && tempo.playbackRate > 0.0 && root > 0.0 ? 0 : 1;
}

int main() {
  auto loaded = eemc::loadModelBundle("models/eemc-models.json");
  if (!loaded) return 1;
  const auto models = std::make_shared<const eemc::ModelBundle>(std::move(loaded).value());
  const eemc::BvhClip clip = eemc::makeSampleWalk();
  game::Rig rig;
  rig.bones = {{-1, {0, 0, 95}}, {0, {0, 0, 37}},   {1, {0, 0, 20}},  {0, {-10, 0, -5}}, {3, {0, 0, -44}},
               {4, {0, 0, -42}}, {0, {10, 0, -5}},  {6, {0, 0, -44}}, {7, {0, 0, -42}},  {1, {-18, 0, 18}},
               {9, {0, 0, -28}}, {10, {0, 0, -25}}, {1, {18, 0, 18}}, {12, {0, 0, -28}}, {13, {0, 0, -25}}};
  rig.roles = {0, 1, 2, 3, 6, 4, 7, 5, 8, 9, 12, 10, 13, 11, 14};
  return run(clip.skeleton, models, 30) + run(rig, models, 30);
}
