#pragma once
// evaluate-edits' legibility section: the gait recogniser (include/eemc/offline/gait_recogniser.hpp)
// names the emotion of every held-out neutral walk's six edits, beside its reading of the actors'
// clips, each left out of its training (the ceiling), and of the unedited walks (the floor); and how far apart the six edits
// of one walk are.
#include <algorithm>
#include <array>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <eemc/offline/clip_restyler.hpp>
#include <eemc/offline/clip_tempo.hpp>
#include <eemc/offline/role_track.hpp>

#include "recogniser_data.hpp"

namespace eemc::cli {

// A clip's role positions, each frame in its own heading frame, and its body scale.
struct HeadingFramePoses {
  std::vector<PerRole<Vec3>> frames;
  double bodyScale = 1.0;
};
inline Result<HeadingFramePoses> headingFramePoses(const BvhClip& clip) {
  auto track = roleTrackOf(clip);
  if (!track) return track.error();
  HeadingFramePoses out;
  out.bodyScale = track->bodyScale;
  out.frames.resize(track->frames.size());
  HeadingFrame h;
  for (std::size_t f = 0; f < track->frames.size(); ++f) {
    followHeadingFrame(track->frames[f], h);
    for (std::size_t r = 0; r < kRoleCount; ++r) out.frames[f][r] = h.toLocal(track->frames[f][r]);
  }
  return out;
}

// Mean distance between the same joints of two clips of one skeleton, over the frames both have, in
// body scales.
inline double meanJointDistance(const HeadingFramePoses& a, const HeadingFramePoses& b) {
  double sum = 0.0;
  std::size_t n = 0;
  const std::size_t frames = std::min(a.frames.size(), b.frames.size());
  for (std::size_t f = 0; f < frames; ++f)
    for (std::size_t r = 0; r < kRoleCount; ++r) {
      sum += glm::length(a.frames[f][r] - b.frames[f][r]);
      ++n;
    }
  return n > 0 ? sum / static_cast<double>(n) / a.bodyScale : 0.0;
}

struct LegibilityTally {
  std::array<std::array<int, kRecogniserClassCount>, kRecogniserClassCount> edits{};  // [preset class][read as]
  std::array<int, kRecogniserClassCount> unedited{};
  std::array<int, kRecogniserClassCount> ceilingHits{}, ceilingClips{};
  int walks = 0;
  double closestPairMin = 1e300, closestPairMean = 0.0;
  std::string closestPairWalk, closestPairNames;
};

// One held-out neutral walk: unedited, then toward each preset, as edited (`t[0]`) and retimed by its
// suggested tempo (`t[1]`); the closest pair of its six edits (not retimed).
inline Status tallyWalk(const GaitRecogniser& recogniser, const RecogniserClip& walk, const ExpressionCues& reference,
                        const std::shared_ptr<const ModelBundle>& models, const ControllerSettings& settings, const BvhReadOptions& readOptions,
                        std::array<LegibilityTally, 2>& t) {
  auto clip = readBvhFile(walk.path, readOptions);
  if (!clip) return clip.error();
  auto fail = [&](const Error& e) { return Error{e.code, walk.path + ": " + e.message}; };
  auto plain = recogniser.recognise(walk.track, reference);
  if (!plain) return fail(plain.error());
  std::vector<HeadingFramePoses> edits;
  for (const char* name : kTestEmotions) {
    const EmotionPreset preset = *findEmotionPreset(name);
    auto r = restyleClip(*clip, models, preset.pad, settings);
    if (!r) return fail(r.error());
    auto retimed = applyTempo(r->clip, r->tempo);
    if (!retimed) return fail(retimed.error());
    auto asEdited = recogniser.recognise(r->clip, reference), asRetimed = recogniser.recognise(*retimed, reference);
    if (!asEdited) return fail(asEdited.error());
    if (!asRetimed) return fail(asRetimed.error());
    ++t[0].edits[*recogniserClassOf(name)][asEdited->best];
    ++t[1].edits[*recogniserClassOf(name)][asRetimed->best];
    auto poses = headingFramePoses(r->clip);
    if (!poses) return fail(poses.error());
    edits.push_back(std::move(*poses));
  }
  double closest = 1e300;
  std::string names;
  for (std::size_t i = 0; i < edits.size(); ++i)
    for (std::size_t j = i + 1; j < edits.size(); ++j) {
      const double d = meanJointDistance(edits[i], edits[j]);
      if (d < closest) closest = d, names = std::string(kTestEmotions[i]) + "-" + kTestEmotions[j];
    }
  for (LegibilityTally& k : t) {
    ++k.unedited[plain->best];
    ++k.walks;
    k.closestPairMean += closest;
    if (closest < k.closestPairMin) k.closestPairMin = closest, k.closestPairWalk = walk.stem, k.closestPairNames = names;
  }
  return {};
}

inline std::string legibilityTable(const LegibilityTally& t, const std::string& title) {
  std::ostringstream md;
  char buf[256];
  md << "\n### " << title << "\n\n| preset | read as:";
  for (auto c : kRecogniserClasses) md << " " << c << " |";
  md << " top-1 | ceiling (actors' clips, left out) |\n|---|---";
  for (std::size_t c = 0; c < kRecogniserClassCount; ++c) md << "|---";
  md << "|---|\n";
  int legible = 0;
  for (const char* name : kTestEmotions) {
    const std::size_t p = *recogniserClassOf(name);
    md << "| " << name << " |";
    int total = 0;
    for (int v : t.edits[p]) total += v;
    for (int v : t.edits[p]) md << " " << v << " |";
    const double share = total > 0 ? static_cast<double>(t.edits[p][p]) / total : 0.0;
    legible += share >= 0.75;
    std::snprintf(buf, sizeof buf, " **%.0f %%** | %d/%d |\n", 100.0 * share, t.ceilingHits[p], t.ceilingClips[p]);
    md << buf;
  }
  md << "| *unedited (floor)* |";
  for (int v : t.unedited) md << " " << v << " |";
  std::snprintf(buf, sizeof buf, " | %d/%d Neutral |\n", t.ceilingHits[0], t.ceilingClips[0]);
  md << buf;
  std::snprintf(buf, sizeof buf,
                "\nPresets named top-1 on at least 75 %% of the walks: **%d of 6**. Closest pair of one walk's six edits: mean %.3f, "
                "least %.3f body scales (%s, %s).\n",
                legible, t.closestPairMean / std::max(1, t.walks), t.closestPairMin, t.closestPairNames.c_str(), t.closestPairWalk.c_str());
  md << buf;
  return md.str();
}

// The section: the shipped configuration, as `eemc edit` gives it and with its suggested tempo applied.
inline Result<std::string> evaluateLegibility(const Args& args, const std::shared_ptr<const ModelBundle>& models, const ControllerSettings& settings,
                                              const BvhReadOptions& readOptions) {
  auto recogniser = loadRecogniser(args);
  if (!recogniser) return recogniser.error();
  auto clips = loadRecogniserClips(args);
  if (!clips) return clips.error();
  auto refs = neutralReferences(*clips);
  if (!refs) return refs.error();
  std::ostringstream md;
  int walks = 0;
  for (const auto& c : *clips) walks += !c.training && c.recogniserClass == 0;
  md << "\n## Legibility (the gait recogniser)\n\n"
     << "The gait recogniser (docs/evaluation-notes.md, Legibility) names the emotion of each of the " << walks
     << " held-out neutral walks (their even takes, straight and turning) restyled toward each preset. Rows: the preset asked for; columns: "
        "what the recogniser reads; *ceiling*: how many of the actors' own clips of that emotion it names rightly, each left out of its training in "
        "turn; "
        "*floor*: what it reads in the walks unedited. *Closest pair*: the least mean joint distance, in each clip's heading "
        "frame, between two of one walk's six edits.\n";
  std::array<LegibilityTally, 2> t;
  for (LegibilityTally& k : t) k.ceilingHits = recogniser->ceilingHits, k.ceilingClips = recogniser->ceilingClips;
  for (const auto& c : *clips)
    if (!c.training && c.recogniserClass == 0)
      if (Status st = tallyWalk(recogniser->model, c, refs->at(c.name.dataset), models, settings, readOptions, t); !st) return st.error();
  md << legibilityTable(t[0], "As edited (the clip's own timing)") << legibilityTable(t[1], "With the suggested tempo applied");
  return md.str();
}

}  // namespace eemc::cli
