#pragma once
// The labelled walks of the shared data, as the expression layer's learner and its evaluation read them.
#include <filesystem>
#include <string>
#include <vector>

#include <eemc/offline/expression_learning.hpp>

#include "cli_util.hpp"

namespace eemc::cli {

// A clip of the data whose name parses and whose style has a label, not yet read.
struct LabelledClipPath {
  std::string path, stem;
  DatasetClipName name;
  std::size_t label = 0;
};

// The data's *PART*.bvh clips whose content `acceptContent` takes and whose style has a label, sorted;
// `unlabelled` (when given) counts the accepted ones whose style has none.
template <class AcceptContent>
Result<std::vector<LabelledClipPath>> findLabelledClips(const Args& args, std::string_view part, AcceptContent&& acceptContent,
                                                        int* unlabelled = nullptr) {
  auto paths = findDataClips(args, part);
  if (!paths) return paths.error();
  std::vector<LabelledClipPath> out;
  for (const std::string& p : *paths) {
    LabelledClipPath c;
    c.path = p;
    c.stem = std::filesystem::path(p).stem().string();
    auto name = parseDatasetClipName(c.stem);
    if (!name || !acceptContent(std::string_view(name->content))) continue;
    auto label = labelOfStyle(name->style);
    if (!label) {
      if (unlabelled) ++*unlabelled;
      continue;
    }
    c.name = *name;
    c.label = *label;
    out.push_back(std::move(c));
  }
  return out;
}

struct LabelledWalk {
  std::string path, stem;
  DatasetClipName name;
  std::size_t label = 0;
  BvhClip clip;
  ClipExpressionStats stats;
};

// Every walk (*_walk_*.bvh) whose style has a label; `notes` collects the clips left out and why.
inline Result<std::vector<LabelledWalk>> loadLabelledWalks(const Args& args, std::vector<std::string>& notes) {
  BvhReadOptions readOptions;
  if (auto e = parseBvhReadOptions(args, readOptions); !e.empty()) return makeError(ErrorCode::kInvalidArgument, e);
  int unlabelled = 0;
  auto found = findLabelledClips(
      args, "_walk_", [](std::string_view content) { return content == "walk"; }, &unlabelled);
  if (!found) return found.error();
  std::vector<LabelledWalk> out;
  for (const LabelledClipPath& c : *found) {
    LabelledWalk w;
    w.path = c.path;
    w.stem = c.stem;
    w.name = c.name;
    w.label = c.label;
    auto clip = readBvhFile(c.path, readOptions);
    if (!clip) return clip.error();
    auto stats = clipExpressionStats(*clip);
    if (!stats) {
      notes.push_back(w.stem + ": left out: " + stats.error().message);
      continue;
    }
    w.clip = std::move(*clip);
    w.stats = *stats;
    out.push_back(std::move(w));
  }
  if (unlabelled) notes.push_back(std::to_string(unlabelled) + " walks of unlabelled styles left out");
  return out;
}

// The neutral walks along a turn (*_walk-turn-left_normal_*.bvh): their pace widens the layer's
// neutral pace (NeutralPace), nothing else is learned from them. Data without turning walks has none.
inline Result<std::vector<ClipExpressionStats>> loadNeutralTurningWalks(const Args& args, std::vector<std::string>& notes) {
  BvhReadOptions readOptions;
  if (auto e = parseBvhReadOptions(args, readOptions); !e.empty()) return makeError(ErrorCode::kInvalidArgument, e);
  auto found = findLabelledClips(args, "_walk-turn-left_", [](std::string_view content) { return content == "walk-turn-left"; });
  std::vector<ClipExpressionStats> out;
  if (!found && found.error().code == ErrorCode::kNotFound) return out;
  if (!found) return found.error();
  for (const LabelledClipPath& c : *found) {
    if (kEmotionLabels[c.label].key != "neutral") continue;
    auto clip = readBvhFile(c.path, readOptions);
    if (!clip) return clip.error();
    auto stats = clipExpressionStats(*clip);
    if (!stats) {
      notes.push_back(c.stem + ": left out of the neutral pace: " + stats.error().message);
      continue;
    }
    out.push_back(*stats);
  }
  return out;
}

inline std::vector<LabelledClipStats> statsOf(const std::vector<LabelledWalk>& walks, const std::string& leaveOut = {}) {
  std::vector<LabelledClipStats> s;
  for (const auto& w : walks)
    if (w.stem != leaveOut) s.push_back({w.stem, w.label, w.name.dataset, w.stats});
  return s;
}

}  // namespace eemc::cli
