// examples/engine_loop: a mock game loop. The "engine" has its own skeleton type (Z up, metres,
// float storage, its own bone names) and its own procedural walk; EEMC sees it only through
// eemc::SkeletonTraits. Four characters walk with different emotions requested over time.
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <eemc/eemc.hpp>

namespace game {

struct Bone {
  std::string name;
  int parent;
  float bind[3];  // metres, Z up, the character faces +Y
};

struct Rig {
  std::vector<Bone> bones;
  std::array<int, eemc::kRoleCount> roleBone{};
  int find(const char* n) const {
    for (std::size_t i = 0; i < bones.size(); ++i) if (bones[i].name == n) return static_cast<int>(i);
    return -1;
  }
};

Rig makeRig() {
  Rig r;
  r.bones = {{"root_pelvis", -1, {0, 0, 0.95f}}, {"spine_01", 0, {0, 0, 0.12f}},   {"spine_03", 1, {0, 0, 0.25f}},
             {"neck_01", 2, {0, 0, 0.2f}},       {"head", 3, {0, 0, 0.1f}},        {"thigh_l", 0, {-0.1f, 0, -0.05f}},
             {"calf_l", 5, {0, 0, -0.44f}},      {"foot_l", 6, {0, 0, -0.42f}},    {"thigh_r", 0, {0.1f, 0, -0.05f}},
             {"calf_r", 8, {0, 0, -0.44f}},      {"foot_r", 9, {0, 0, -0.42f}},    {"upperarm_l", 2, {-0.18f, 0, 0.18f}},
             {"lowerarm_l", 11, {0, 0, -0.28f}}, {"hand_l", 12, {0, 0, -0.25f}},   {"upperarm_r", 2, {0.18f, 0, 0.18f}},
             {"lowerarm_r", 14, {0, 0, -0.28f}}, {"hand_r", 15, {0, 0, -0.25f}}};
  const char* roles[eemc::kRoleCount] = {"root_pelvis", "spine_03", "neck_01", "thigh_l", "thigh_r", "calf_l", "calf_r", "foot_l",
                                         "foot_r", "upperarm_l", "upperarm_r", "lowerarm_l", "lowerarm_r", "hand_l", "hand_r"};
  for (std::size_t i = 0; i < eemc::kRoleCount; ++i) r.roleBone[i] = r.find(roles[i]);
  return r;
}

// The engine's own animation: a walk cycle along +Y, as local rotations and translations.
void animate(const Rig& rig, double t, double phaseOffset, std::vector<eemc::Vec3>& trans, std::vector<eemc::Quat>& rot) {
  const double ph = 2.0 * eemc::kPi * t / 1.1 + phaseOffset;
  for (std::size_t b = 0; b < rig.bones.size(); ++b) {
    trans[b] = {rig.bones[b].bind[0], rig.bones[b].bind[1], rig.bones[b].bind[2]};
    rot[b] = eemc::Quat(1, 0, 0, 0);
  }
  trans[0] = {0.02 * std::sin(ph), 1.25 * t, 0.95 + 0.015 * std::cos(2 * ph)};
  auto aboutX = [](double rad) { return eemc::axisAngle({1, 0, 0}, rad); };
  for (int side = 0; side < 2; ++side) {
    const double p = ph + side * eemc::kPi;
    rot[rig.find(side ? "thigh_r" : "thigh_l")] = aboutX(0.42 * std::sin(p));                              // + swings forward
    rot[rig.find(side ? "calf_r" : "calf_l")] = aboutX(-0.1 - 0.8 * std::pow(std::max(0.0, std::cos(p - 0.35)), 2));  // flex back
    rot[rig.find(side ? "upperarm_r" : "upperarm_l")] = aboutX(-0.3 * std::sin(p));
    rot[rig.find(side ? "lowerarm_r" : "lowerarm_l")] = aboutX(0.25);
  }
}

}  // namespace game

template <>
struct eemc::SkeletonTraits<game::Rig> {
  static int jointCount(const game::Rig& r) { return static_cast<int>(r.bones.size()); }
  static int parent(const game::Rig& r, int j) { return r.bones[j].parent; }
  static Vec3 restOffset(const game::Rig& r, int j) { return {r.bones[j].bind[0], r.bones[j].bind[1], r.bones[j].bind[2]}; }
  static int roleJoint(const game::Rig& r, Role role) { return r.roleBone[eemc::index(role)]; }
  static Axis upAxis(const game::Rig&) { return Axis::kZ; }
  static double metresPerUnit(const game::Rig&) { return 1.0; }
};

int main(int argc, char** argv) {
  const std::string models = argc > 1 ? argv[1] : std::string(EEMC_SOURCE_DIR) + "/models";
  auto bundle = eemc::ModelBundle::load(models + "/eemc-models.json");
  if (!bundle) { std::fprintf(stderr, "engine_loop: %s\n", bundle.error().message.c_str()); return 1; }
  auto shared = std::make_shared<const eemc::ModelBundle>(std::move(bundle).value());
  const game::Rig rig = game::makeRig();

  struct Character {
    std::string name;
    const char* first;   // requested at t = 2 s
    const char* second;  // requested at t = 6 s
    eemc::EmotionController<game::Rig> ctl;
    std::vector<eemc::Vec3> t, outT;
    std::vector<eemc::Quat> r, outR;
    double clock = 0.0;  // the character's own animation time: it runs at the edit's suggested rate
  };
  std::vector<Character> crowd;
  const char* plan[4][2] = {{"Sad", "Happy"}, {"Angry", "Tired"}, {"Afraid", "Confident"}, {"Happy", nullptr}};
  // One controller per character; characters of one rig are siblings of the first, sharing its IK tables.
  auto first = eemc::EmotionController<game::Rig>::create(rig, shared);
  if (!first) { std::fprintf(stderr, "engine_loop: %s\n", first.error().message.c_str()); return 1; }
  for (int i = 0; i < 4; ++i) {
    const std::size_t n = rig.bones.size();
    crowd.push_back({"npc" + std::to_string(i), plan[i][0], plan[i][1], i == 0 ? *first : first->sibling(), std::vector<eemc::Vec3>(n),
                     std::vector<eemc::Vec3>(n), std::vector<eemc::Quat>(n), std::vector<eemc::Quat>(n)});
  }

  const double dt = 1.0 / 60.0;  // the game runs at 60 Hz; EEMC's keyframes stay at 1/6 s of motion
  int failures = 0;
  for (int frame = 0; frame <= 600; ++frame) {
    const double now = frame * dt;
    for (std::size_t i = 0; i < crowd.size(); ++i) {
      Character& c = crowd[i];
      if (frame == 120) failures += !c.ctl.setTargetPAD(eemc::findEmotionPreset(c.first)->pad).ok();
      if (frame == 360 && c.second) failures += !c.ctl.setTargetPAD(eemc::findEmotionPreset(c.second)->pad).ok();
      // Tempo: the controller suggests a playback rate for the walk cycle (the actors' cadence for the
      // emotion); this game applies it to its clip clock, and the root follows the clip. A game that
      // blends walks of several stride lengths would also use suggestedTempo().stepLengthScale.
      c.clock += dt * c.ctl.suggestedTempo().playbackRate;
      game::animate(rig, c.clock, 0.7 * static_cast<double>(i), c.t, c.r);
      if (auto st = c.ctl.update(c.t, c.r, dt, c.outT, c.outR); !st) {
        std::fprintf(stderr, "%s frame %d: %s\n", c.name.c_str(), frame, st.error().message.c_str());
        ++failures;
      }
      // ... the engine would now skin c.outT / c.outR ...
    }
    if (frame % 60 == 0) {
      std::printf("t=%4.1fs", now);
      for (const Character& c : crowd) {
        const eemc::Classification k = c.ctl.classify();
        std::printf(" | %s %-9s %+.2f %+.2f %+.2f (%s) x%.2f", c.name.c_str(), std::string(k.nearest.label->display).c_str(), k.live.p,
                    k.live.a, k.live.d, eemc::toString(c.ctl.synthesisStatus()), c.ctl.suggestedTempo().playbackRate);
      }
      std::printf("\n");
    }
  }
  for (const Character& c : crowd) {
    const eemc::TempoSuggestion t = c.ctl.suggestedTempo();
    if (c.ctl.expressionActive() && !(t.playbackRate > 0.2 && t.playbackRate < 5.0 && t.playbackRate != 1.0)) {
      std::fprintf(stderr, "%s: no tempo suggested for the edit shown (rate %.3f)\n", c.name.c_str(), t.playbackRate);
      ++failures;
    }
    if (c.ctl.synthesisStatus() != eemc::SynthesisStatus::kReady) {
      std::fprintf(stderr, "%s: synthesis did not finish\n", c.name.c_str());
      ++failures;
    }
  }
  std::printf("%s\n", failures ? "engine_loop: FAILED" : "engine_loop: every frame updated, every request synthesised");
  return failures ? 1 : 0;
}
