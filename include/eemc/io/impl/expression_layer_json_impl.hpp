#pragma once
// Bodies of the eemc-expression JSON reader and writer (included by io/expression_layer_json.hpp).
#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>

#include <eemc/io/impl/json_reader.hpp>
#include <eemc/models/expression_layer.hpp>

namespace eemc {

struct ExpressionLayerReader {
  static bool readVec3(const detail::Json& j, const std::string& path, Vec3& out, detail::LoadIssues& issues) {
    const detail::Json* a = detail::asArray(j, path, issues);
    if (!a) return false;
    if (a->size() != 3) {
      issues.add(path, "needs 3 numbers, got " + std::to_string(a->size()));
      return false;
    }
    for (std::size_t i = 0; i < 3; ++i)
      if (!detail::asFiniteDouble((*a)[i], detail::indexPath(path, i), out[static_cast<int>(i)], issues)) return false;
    return true;
  }

  static bool readTerms(const detail::Json& j, const std::string& path, std::array<double, kPhaseTerms>& out, detail::LoadIssues& issues) {
    const detail::Json* a = detail::asArray(j, path, issues);
    if (!a) return false;
    if (a->size() != kPhaseTerms) {
      issues.add(path, "needs " + std::to_string(kPhaseTerms) + " phase terms (mean, cos, sin, cos 2x, sin 2x), got " + std::to_string(a->size()));
      return false;
    }
    for (std::size_t t = 0; t < kPhaseTerms; ++t)
      if (!detail::asFiniteDouble((*a)[t], detail::indexPath(path, t), out[t], issues)) return false;
    return true;
  }

  static Result<ExpressionLayer> build(const detail::Json& root, detail::LoadIssues& issues) {
    ExpressionLayer layer;
    std::string fmt;
    if (const detail::Json* f = detail::member(root, "", "format", issues); f && detail::asString(*f, "format", fmt, issues)) {
      if (fmt != ExpressionLayer::kFormat)
        issues.add("format", "expected \"eemc-expression\", got \"" + fmt.substr(0, 40) + "\"", ErrorCode::kUnsupported);
    }
    std::int64_t version = 0;
    if (const detail::Json* v = detail::member(root, "", "format_version", issues); v && detail::asInt(*v, "format_version", version, issues)) {
      if (version != ExpressionLayer::kFormatVersion)
        issues.add("format_version", "unsupported version " + std::to_string(version) + " (this library reads 1)", ErrorCode::kUnsupported);
    }
    if (!issues.ok()) return issues.toError();
    if (const detail::Json* k = detail::member(root, "", "kernel_width", issues);
        k && detail::asFiniteDouble(*k, "kernel_width", layer.kernelWidth_, issues)) {
      if (!(layer.kernelWidth_ > 0.0 && layer.kernelWidth_ <= 2.0))
        issues.add("kernel_width", "must be in (0, 2], got " + detail::formatNumber(layer.kernelWidth_));
    }
    if (const detail::Json* segs = detail::member(root, "", "segments", issues)) {
      const detail::Json* a = detail::asArray(*segs, "segments", issues);
      bool same = a && a->size() == kExpressionSegmentCount;
      for (std::size_t s = 0; same && s < kExpressionSegmentCount; ++s)
        same = (*a)[s].is_string() && (*a)[s].get<std::string>() == kExpressionSegmentNames[s];
      if (a && !same)
        issues.add("segments", "must list lower_trunk, upper_trunk, head, l_upper_arm, r_upper_arm, l_forearm, r_forearm in this order");
    }
    const detail::Json* styles = detail::member(root, "", "styles", issues);
    if (!styles || !issues.ok()) return issues.toError();
    if (!styles->is_object()) {
      issues.add("styles", std::string("expected an object of label keys, got ") + detail::jsonTypeName(*styles));
      return issues.toError();
    }
    for (auto it = styles->begin(); it != styles->end(); ++it) {
      const std::string path = detail::joinPath("styles", it.key());
      const std::optional<std::size_t> found = emotionLabelIndex(it.key());
      if (!found) {
        issues.add(path, "unknown emotion label (see include/eemc/models/emotion_labels.hpp)");
        continue;
      }
      const std::size_t label = *found;
      if (kEmotionLabels[label].key == "neutral") {
        issues.add(path, "neutral is the reference: it carries no style");
        continue;
      }
      ExpressionStyle st;
      st.present = true;
      const detail::Json& j = it.value();
      std::int64_t clips = 0;
      if (const detail::Json* c = detail::member(j, path, "clips", issues); c && detail::asInt(*c, path + ".clips", clips, issues))
        st.clips = static_cast<int>(std::clamp<std::int64_t>(clips, -1, 1 << 30));
      if (const detail::Json* sw = detail::member(j, path, "swing", issues)) {
        for (std::size_t s = 0; s < kExpressionSegmentCount; ++s) {
          const std::string sp = path + ".swing." + std::string(kExpressionSegmentNames[s]);
          const detail::Json* terms = detail::member(*sw, path + ".swing", kExpressionSegmentNames[s], issues);
          const detail::Json* a = terms ? detail::asArray(*terms, sp, issues) : nullptr;
          if (!a) continue;
          if (a->size() != kPhaseTerms) {
            issues.add(sp, "needs " + std::to_string(kPhaseTerms) + " phase terms, got " + std::to_string(a->size()));
            continue;
          }
          for (std::size_t t = 0; t < kPhaseTerms; ++t) readVec3((*a)[t], detail::indexPath(sp, t), st.swing[s][t], issues);
        }
      }
      if (const detail::Json* ph = detail::member(j, path, "pelvis_height", issues)) readTerms(*ph, path + ".pelvis_height", st.pelvisHeight, issues);
      const std::pair<const char*, double*> scalars[] = {{"stance_width", &st.stanceWidth},
                                                         {"cadence_ratio", &st.cadenceRatio},
                                                         {"speed_ratio", &st.speedRatio},
                                                         {"step_length_ratio", &st.stepLengthRatio}};
      for (auto [name, dst] : scalars)
        if (const detail::Json* v = detail::member(j, path, name, issues)) detail::asFiniteDouble(*v, path + "." + name, *dst, issues);
      if (issues.ok()) ExpressionLayerValidator::check(st, path, issues);
      layer.styles_[label] = st;
    }
    readPace(root, layer.pace_, issues);
    if (!issues.ok()) return issues.toError();
    return layer;
  }

  // "neutral_pace": {"cadence": [low, high], "speed": [low, high]}, optional (older files have none).
  static void readPace(const detail::Json& root, NeutralPace& pace, detail::LoadIssues& issues) {
    const detail::Json* p = detail::member(root, "", "neutral_pace", issues, false);
    if (!p) return;
    const struct {
      const char* name;
      double *low, *high;
    } ranges[] = {{"cadence", &pace.cadenceLow, &pace.cadenceHigh}, {"speed", &pace.speedLow, &pace.speedHigh}};
    for (auto [name, low, high] : ranges) {
      const std::string path = std::string("neutral_pace.") + name;
      const detail::Json* r = detail::member(*p, "neutral_pace", name, issues);
      const detail::Json* a = r ? detail::asArray(*r, path, issues) : nullptr;
      if (!a) continue;
      if (a->size() != 2) {
        issues.add(path, "needs [low, high], got " + std::to_string(a->size()) + " values");
        continue;
      }
      detail::asFiniteDouble((*a)[0], detail::indexPath(path, 0), *low, issues);
      detail::asFiniteDouble((*a)[1], detail::indexPath(path, 1), *high, issues);
    }
    pace.present = true;
    if (issues.ok()) ExpressionLayerValidator::check(pace, issues);
  }
};

inline Result<ExpressionLayer> parseExpressionLayer(std::string_view jsonText, std::string_view sourceName) {
  auto root = detail::parseJson(jsonText, sourceName, detail::JsonNumbers::kFloat64);
  if (!root) return root.error();
  detail::LoadIssues issues{std::string(sourceName)};
  return ExpressionLayerReader::build(*root, issues);
}

inline Result<ExpressionLayer> loadExpressionLayer(const std::filesystem::path& path) {
  auto text = detail::readTextFile(path);
  if (!text) return text.error();
  return parseExpressionLayer(*text, path.string());
}

inline std::string expressionLayerToJson(const ExpressionLayer& layer, std::string_view provenance) {
  auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return std::string(buf);
  };
  std::string out = "{\n  \"format\": \"eemc-expression\",\n  \"format_version\": 1,\n";
  out += "  \"phase\": \"GaitPhaseEstimator: 0 = left ankle leading the travel most, 0.5 = right\",\n";
  out += "  \"terms\": \"c0 + c1 cos(2 pi phase) + c2 sin(2 pi phase) + c3 cos(4 pi phase) + c4 sin(4 pi phase)\",\n";
  out += "  \"kernel_width\": " + num(layer.kernelWidth()) + ",\n  \"segments\": [";
  for (std::size_t s = 0; s < kExpressionSegmentCount; ++s) out += (s ? ", \"" : "\"") + std::string(kExpressionSegmentNames[s]) + "\"";
  out += "],\n";
  if (!provenance.empty()) out += "  \"provenance\": " + std::string(provenance) + ",\n";
  out += "  \"styles\": {";
  bool first = true;
  for (std::size_t l = 0; l < kLabelCount; ++l) {
    const ExpressionStyle& st = layer.style(l);
    if (!st.present) continue;
    out += first ? "\n" : ",\n";
    first = false;
    out += "    \"" + std::string(kEmotionLabels[l].key) + "\": {\n      \"clips\": " + std::to_string(st.clips) + ",\n      \"swing\": {";
    for (std::size_t s = 0; s < kExpressionSegmentCount; ++s) {
      out += (s ? ",\n        \"" : "\n        \"") + std::string(kExpressionSegmentNames[s]) + "\": [";
      for (std::size_t t = 0; t < kPhaseTerms; ++t) {
        const Vec3& v = st.swing[s][t];
        out += (t ? ", [" : "[") + num(v.x) + ", " + num(v.y) + ", " + num(v.z) + "]";
      }
      out += "]";
    }
    out += "},\n      \"pelvis_height\": [";
    for (std::size_t t = 0; t < kPhaseTerms; ++t) out += (t ? ", " : "") + num(st.pelvisHeight[t]);
    out += "],\n      \"stance_width\": " + num(st.stanceWidth) + ",\n      \"cadence_ratio\": " + num(st.cadenceRatio) +
           ",\n      \"speed_ratio\": " + num(st.speedRatio) + ",\n      \"step_length_ratio\": " + num(st.stepLengthRatio) + "\n    }";
  }
  out += "\n  }";
  if (const NeutralPace& p = layer.neutralPace(); p.present)
    out += ",\n  \"neutral_pace\": {\"cadence\": [" + num(p.cadenceLow) + ", " + num(p.cadenceHigh) + "], \"speed\": [" + num(p.speedLow) + ", " +
           num(p.speedHigh) + "]}";
  out += "\n}\n";
  return out;
}

}  // namespace eemc
