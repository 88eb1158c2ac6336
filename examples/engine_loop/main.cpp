// examples/engine_loop: a mock game loop. The "engine" has its own skeleton type and walk
// (game_rig.hpp); EEMC sees it only through eemc::SkeletonTraits. Four characters walk with different
// emotions requested over time. The models come from the binary pack (models/eemc-models.pack), which
// loads without a JSON parser; model_pack.cpp compiles its reader once.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <eemc/io/model_pack.hpp>
#include <eemc/models/emotion_labels.hpp>

#include "game_rig.hpp"

int main(int argc, char** argv) {
  const std::string models = argc > 1 ? argv[1] : std::string(EEMC_SOURCE_DIR) + "/models";
  auto bundle = eemc::loadModelPack(models + "/eemc-models.pack");
  if (!bundle) {
    std::fprintf(stderr, "engine_loop: %s\n", bundle.error().message.c_str());
    return 1;
  }
  auto shared = std::make_shared<const eemc::ModelBundle>(std::move(bundle).value());
  const game::Rig rig = game::makeRig();

  struct Character {
    std::string name;
    const char* first;   // requested at t = 2 s
    const char* second;  // requested at t = 6 s
    eemc::EmotionController<game::Rig> ctl;
    std::vector<game::Transform> pose, shown;  // the engine's own buffers, handed over as they are
    double clock = 0.0;                        // the character's own animation time: it runs at the edit's suggested rate
    double capsule = 0.0;                      // how far the character's capsule went: the root's motion, scaled by the tempo
    double animated = 0.0;                     // how far the animation's root went
  };
  std::vector<Character> crowd;
  const char* plan[4][2] = {{"Sad", "Happy"}, {"Angry", "Tired"}, {"Afraid", "Confident"}, {"Happy", nullptr}};
  // One controller per character; characters of one rig are siblings of the first, sharing its IK tables.
  auto first = eemc::EmotionController<game::Rig>::create(rig, shared);
  if (!first) {
    std::fprintf(stderr, "engine_loop: %s\n", first.error().message.c_str());
    return 1;
  }
  for (int i = 0; i < 4; ++i) {
    const std::size_t n = rig.bones.size();
    crowd.push_back({"npc" + std::to_string(i), plan[i][0], plan[i][1], i == 0 ? *first : first->sibling(), std::vector<game::Transform>(n),
                     std::vector<game::Transform>(n)});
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
      game::animate(rig, c.clock, 0.7 * static_cast<double>(i), c.pose);
      if (auto st = c.ctl.update(c.pose, dt, c.shown); !st) {
        std::fprintf(stderr, "%s frame %d: %s\n", c.name.c_str(), frame, st.error().message.c_str());
        ++failures;
      }
      // Root motion: the clip already runs at the suggested rate, so the capsule takes the rest of the
      // suggested speed on the root's own travel.
      c.capsule += c.ctl.rootDisplacement(true).y;
      c.animated += frame > 0 ? 1.25 * dt * c.ctl.suggestedTempo().playbackRate : 0.0;
      // ... the engine would now skin c.shown ...
    }
    if (frame % 60 == 0) {
      std::printf("t=%4.1fs", now);
      for (const Character& c : crowd) {
        const eemc::Classification k = c.ctl.classify();
        std::printf(" | %s %-9s %+.2f %+.2f %+.2f (%s) x%.2f", c.name.c_str(), std::string(k.nearest.label->display).c_str(), k.live.p, k.live.a,
                    k.live.d, eemc::toString(c.ctl.synthesisStatus()), c.ctl.suggestedTempo().playbackRate);
      }
      std::printf("\n");
    }
  }
  for (const Character& c : crowd) {
    std::printf("%s: the capsule went %.2f m where the clip's root went about %.2f m\n", c.name.c_str(), c.capsule, c.animated);
    if (!(c.capsule > 0.0)) {
      std::fprintf(stderr, "%s: no root motion\n", c.name.c_str());
      ++failures;
    }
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
