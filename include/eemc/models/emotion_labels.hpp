#pragma once
// The 14 emotion labels of docs/method.md (key, display name, source styles, PAD), the user presets, and the
// "closest emotion" rule: nearest label by Euclidean distance in PAD (first in table order on a tie).
#include <algorithm>
#include <array>
#include <cctype>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include <eemc/core/pad.hpp>
#include <eemc/core/result.hpp>

namespace eemc {

struct EmotionLabel {
  std::string_view key;           // unique, e.g. "happy_2"
  std::string_view display;       // shown to users; several keys share one, e.g. "Happy"
  std::string_view sourceStyles;  // Bandai dataset-style names labelled with it, e.g. "1-old, 2-elderly"
  Pad pad;
};

inline constexpr std::array<EmotionLabel, 14> kEmotionLabels = {{
    {"neutral", "Neutral", "1-normal, 2-normal", {0.05f, -0.05f, 0.00f}},
    {"happy", "Happy", "1-happy", {0.80f, 0.50f, 0.15f}},
    {"happy_2", "Happy", "2-youthful", {0.60f, 0.40f, 0.10f}},
    {"sad", "Sad", "1-sad", {-0.60f, -0.40f, -0.30f}},
    {"angry", "Angry", "1-angry", {-0.50f, 0.80f, 0.90f}},
    {"proud", "Proud", "1-proud", {0.40f, 0.20f, 0.35f}},
    {"afraid", "Afraid", "1-not-confident", {-0.60f, 0.70f, -0.80f}},
    {"confident", "Confident", "1-giant", {0.30f, 0.30f, 0.90f}},
    {"confident_2", "Confident", "1-masculinity", {0.25f, 0.15f, 0.40f}},
    {"confident_3", "Confident", "2-masculine", {0.30f, 0.40f, 0.60f}},
    {"exhausted", "Exhausted", "1-old, 2-elderly", {-0.10f, -0.60f, -0.15f}},
    {"tired", "Tired", "1-tired", {0.10f, -0.70f, -0.20f}},
    {"tired_2", "Tired", "2-exhausted", {0.10f, -0.75f, -0.25f}},
    {"active", "Active", "1-active, 2-active", {0.10f, 0.60f, 0.40f}},
}};

struct EmotionPreset {
  std::string_view name;
  Pad pad;
};

// User-facing presets (GUI buttons, CLI --emotion names). "Tired" and "Exhausted" are one preset.
inline constexpr std::array<EmotionPreset, 10> kEmotionPresets = {{
    {"Sad", {-0.6f, -0.4f, -0.3f}},
    {"Confident", {0.3f, 0.3f, 0.9f}},
    {"Tired", {0.1f, -0.75f, -0.25f}},
    {"Exhausted", {0.1f, -0.75f, -0.25f}},
    {"Afraid", {-0.6f, 0.7f, -0.8f}},
    {"Angry", {-0.5f, 0.8f, 0.9f}},
    {"Happy", {0.8f, 0.5f, 0.15f}},
    {"Neutral", {0.05f, -0.05f, 0.0f}},
    {"Proud", {0.4f, 0.2f, 0.35f}},
    {"Active", {0.1f, 0.6f, 0.4f}},
}};

// The six emotions the paper's evaluation edits toward, in its order: every preset name here is in
// kEmotionPresets. The closed loop, the physics evaluation, the restyle example and the benches use them.
inline constexpr std::array<const char*, 6> kTestEmotions = {"Sad", "Confident", "Tired", "Afraid", "Angry", "Happy"};

namespace detail {
inline bool equalsIgnoreCase(std::string_view x, std::string_view y) {
  if (x.size() != y.size()) return false;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(x[i])) != std::tolower(static_cast<unsigned char>(y[i]))) return false;
  }
  return true;
}
}  // namespace detail

// Case-insensitive; surrounding blanks are ignored. kNotFound lists the valid names.
inline Result<EmotionPreset> findEmotionPreset(std::string_view name) {
  while (!name.empty() && std::isspace(static_cast<unsigned char>(name.front()))) name.remove_prefix(1);
  while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back()))) name.remove_suffix(1);
  for (const auto& preset : kEmotionPresets) {
    if (detail::equalsIgnoreCase(preset.name, name)) return preset;
  }
  std::string known;
  for (const auto& preset : kEmotionPresets) {
    if (!known.empty()) known += ", ";
    known += preset.name;
  }
  return makeError(ErrorCode::kNotFound, "unknown emotion '" + std::string(name) + "' (presets: " + known + ")");
}

// Calls visit(style) for each dataset style of a label's comma-separated list ("1-old, 2-elderly").
template <class Visit>
void forEachSourceStyle(const EmotionLabel& label, Visit&& visit) {
  std::string_view list = label.sourceStyles;
  while (!list.empty()) {
    const std::size_t comma = list.find(',');
    std::string_view item = list.substr(0, comma);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    visit(item);
    if (comma == std::string_view::npos) break;
    list.remove_prefix(comma + 1);
  }
}

// Exact, case-sensitive key lookup ("happy_2"); nullptr when absent.
inline const EmotionLabel* findEmotionLabel(std::string_view key) {
  for (const auto& label : kEmotionLabels) {
    if (label.key == key) return &label;
  }
  return nullptr;
}
// The same lookup as an index into kEmotionLabels.
inline std::optional<std::size_t> emotionLabelIndex(std::string_view key) {
  const EmotionLabel* label = findEmotionLabel(key);
  if (!label) return std::nullopt;
  return static_cast<std::size_t>(label - kEmotionLabels.data());
}

struct NearestLabel {
  const EmotionLabel* label = nullptr;
  double distance = 0.0;
};

inline NearestLabel nearestEmotionLabel(const Pad& pad) {
  NearestLabel best{&kEmotionLabels[0], padDistance(pad, kEmotionLabels[0].pad)};
  for (std::size_t i = 1; i < kEmotionLabels.size(); ++i) {
    const double dist = padDistance(pad, kEmotionLabels[i].pad);
    if (dist < best.distance) best = {&kEmotionLabels[i], dist};  // strict: ties keep the earlier label
  }
  return best;
}

// How much nearer `pad` is to its nearest display label than to the nearest label of another display
// name (labels sharing a display name, "Happy" from two datasets, count as one): 0 on the boundary
// between two emotions, large deep inside one. `nearest` is nearestEmotionLabel(pad), when the caller
// has it already.
inline double labelMargin(const Pad& pad, const NearestLabel& nearest) {
  double next = std::numeric_limits<double>::infinity();
  for (const EmotionLabel& l : kEmotionLabels)
    if (l.display != nearest.label->display) next = std::min(next, padDistance(pad, l.pad));
  return next - nearest.distance;
}
inline double labelMargin(const Pad& pad) { return labelMargin(pad, nearestEmotionLabel(pad)); }

}  // namespace eemc
