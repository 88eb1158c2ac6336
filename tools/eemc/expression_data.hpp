#pragma once
// The labelled walks of the shared data, as the expression layer's learner and its evaluation read them.
#include <filesystem>
#include <string>
#include <vector>

#include <eemc/offline/expression_learning.hpp>

#include "cli_util.hpp"

namespace eemc::cli {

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
  auto paths = findDataClips(args, "_walk_");
  if (!paths) return paths.error();
  std::vector<LabelledWalk> out;
  int unlabelled = 0;
  for (const std::string& p : *paths) {
    LabelledWalk w;
    w.path = p;
    w.stem = std::filesystem::path(p).stem().string();
    auto name = parseDatasetClipName(w.stem);
    if (!name || name->content != "walk") continue;
    w.name = *name;
    auto label = labelOfStyle(name->style);
    if (!label) {
      ++unlabelled;
      continue;
    }
    w.label = *label;
    auto clip = readBvhFile(p, readOptions);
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

inline std::vector<LabelledClipStats> statsOf(const std::vector<LabelledWalk>& walks, const std::string& leaveOut = {}) {
  std::vector<LabelledClipStats> s;
  for (const auto& w : walks)
    if (w.stem != leaveOut) s.push_back({w.stem, w.label, w.name.dataset, w.stats});
  return s;
}

}  // namespace eemc::cli
