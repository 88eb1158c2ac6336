#pragma once
// The labelled walks of the shared data as the gait recogniser reads them: straight and turning walks
// of the presets' styles and Neutral, their cue tracks, and each dataset's neutral reference (the mean
// cues of its neutral training takes' windows). `eemc recogniser-features` writes them for training;
// `eemc evaluate-edits` judges with them.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <eemc/io/mlp_json.hpp>
#include <eemc/offline/gait_recogniser.hpp>

#include "cli_util.hpp"
#include "expression_data.hpp"

namespace eemc::cli {

struct RecogniserClip {
  std::string path, stem;
  DatasetClipName name;
  std::size_t recogniserClass = 0;
  bool training = false;
  ExpressionCueTrack track;
};

inline bool isWalkContent(std::string_view content) { return content == "walk" || content == "walk-turn-left"; }

// Every straight or turning walk whose style's label is a recogniser class.
inline Result<std::vector<RecogniserClip>> loadRecogniserClips(const Args& args) {
  BvhReadOptions readOptions;
  if (auto e = parseBvhReadOptions(args, readOptions); !e.empty()) return makeError(ErrorCode::kInvalidArgument, e);
  auto found = findLabelledClips(args, "_walk", isWalkContent);
  if (!found) return found.error();
  std::vector<RecogniserClip> out;
  for (const LabelledClipPath& f : *found) {
    const auto cls = recogniserClassOf(kEmotionLabels[f.label].display);
    if (!cls) continue;
    auto clip = readBvhFile(f.path, readOptions);
    if (!clip) return clip.error();
    auto track = measureExpressionCueTrack(*clip);
    if (!track) return Error{track.error().code, f.path + ": " + track.error().message};
    RecogniserClip c;
    c.path = f.path;
    c.stem = f.stem;
    c.name = f.name;
    c.recogniserClass = *cls;
    c.training = isRecogniserTrainingClip(c.stem, *cls);
    c.track = std::move(*track);
    out.push_back(std::move(c));
  }
  return out;
}

// Per dataset, the mean cues of the windows of its neutral training takes.
inline Result<std::map<int, ExpressionCues>> neutralReferences(const std::vector<RecogniserClip>& clips) {
  std::map<int, ExpressionCues> sum;
  std::map<int, int> count;
  for (const auto& c : clips) {
    if (!c.training || c.recogniserClass != 0) continue;
    for (const auto& w : recogniserWindows(c.track)) {
      const ExpressionCues cues = summariseExpressionCues(c.track, w[0], w[1]);
      ExpressionCues& s = sum[c.name.dataset];
      for (std::size_t i = 0; i < kExpressionCueCount; ++i) s[i] += cues[i];
      ++count[c.name.dataset];
    }
  }
  for (auto& [ds, s] : sum)
    for (double& v : s) v /= count[ds];
  for (const auto& c : clips)
    if (!sum.count(c.name.dataset))
      return makeError(ErrorCode::kNotFound,
                       "dataset " + std::to_string(c.name.dataset) + " has no neutral training walk (" + c.stem + " needs one as its reference)");
  return sum;
}

// The recogniser and its trainer's measure of it on the actors' clips, each clip left out in turn
// ("meta": {"ceiling_hits": [...], "ceiling_clips": [...]}, one entry per class).
struct LoadedRecogniser {
  GaitRecogniser model;
  std::array<int, kRecogniserClassCount> ceilingHits{}, ceilingClips{};
};

// The recogniser beside the model bundle (recogniser.json in the bundle's directory) unless
// --recogniser names one.
inline Result<LoadedRecogniser> loadRecogniser(const Args& args) {
  std::filesystem::path p;
  if (auto given = args.get("--recogniser"))
    p = *given;
  else
    p = std::filesystem::path(modelBundlePath(args.get("--models"))).parent_path() / "recogniser.json";
  auto loaded = detail::readTextFile(p);
  if (!loaded) return loaded.error();
  const std::string& text = *loaded;
  auto mlp = parseMlp(text, p.string());
  if (!mlp) return mlp.error();
  auto model = GaitRecogniser::fromMlp(std::move(mlp).value(), p.string());
  if (!model) return model.error();
  LoadedRecogniser out{std::move(model).value(), {}, {}};
  const auto json = nlohmann::json::parse(text, nullptr, false);
  const auto meta = json.is_object() ? json.find("meta") : json.end();
  auto read = [&](const char* key, std::array<int, kRecogniserClassCount>& to) {
    if (meta == json.end() || !meta->is_object() || !meta->contains(key)) return false;
    const auto& a = (*meta)[key];
    if (!a.is_array() || a.size() != kRecogniserClassCount) return false;
    for (std::size_t c = 0; c < kRecogniserClassCount; ++c) {
      if (!a[c].is_number_integer()) return false;
      to[c] = a[c].get<int>();
    }
    return true;
  };
  if (!read("ceiling_hits", out.ceilingHits) || !read("ceiling_clips", out.ceilingClips))
    return makeError(ErrorCode::kValidationError, p.string() + ": meta.ceiling_hits and meta.ceiling_clips need " +
                                                      std::to_string(kRecogniserClassCount) + " whole numbers each (the trainer writes them)");
  return out;
}

}  // namespace eemc::cli
