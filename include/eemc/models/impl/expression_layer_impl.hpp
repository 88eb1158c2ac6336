#pragma once
// Validator of ExpressionLayer (included by expression_layer.hpp); the JSON reader and writer are in
// io/expression_layer_json.hpp, the binary form in io/model_pack.hpp.
#include <string>
#include <utility>

#include <eemc/models/impl/load_issues.hpp>

namespace eemc {

struct ExpressionLayerValidator {
  // Bounds a sane layer stays within: a swing term beyond half a turn, a pelvis or stance change of
  // more than half the leg length, or a tempo ratio beyond 10x is a broken file, not a style.
  static constexpr double kMaxSwing = kPi / 2.0;
  static constexpr double kMaxLength = 0.5;
  static constexpr double kMinRatio = 0.1, kMaxRatio = 10.0;

  static void check(const ExpressionStyle& st, const std::string& path, detail::LoadIssues& issues) {
    for (std::size_t s = 0; s < kExpressionSegmentCount; ++s)
      for (std::size_t t = 0; t < kPhaseTerms; ++t) {
        const Vec3& v = st.swing[s][t];
        const double n = glm::length(v);
        if (!std::isfinite(n) || n > kMaxSwing)
          issues.add(detail::indexPath(path + ".swing." + std::string(kExpressionSegmentNames[s]), t),
                     "must be a finite rotation of at most pi/2 rad, got magnitude " + detail::formatNumber(n));
      }
    for (std::size_t t = 0; t < kPhaseTerms; ++t)
      if (!(std::abs(st.pelvisHeight[t]) <= kMaxLength))
        issues.add(detail::indexPath(path + ".pelvis_height", t),
                   "must be finite and within +-0.5 (of L), got " + detail::formatNumber(st.pelvisHeight[t]));
    if (!(std::abs(st.stanceWidth) <= kMaxLength))
      issues.add(path + ".stance_width", "must be finite and within +-0.5 (of L), got " + detail::formatNumber(st.stanceWidth));
    const std::pair<const char*, double> ratios[] = {
        {"cadence_ratio", st.cadenceRatio}, {"speed_ratio", st.speedRatio}, {"step_length_ratio", st.stepLengthRatio}};
    for (auto [name, r] : ratios)
      if (!(r >= kMinRatio && r <= kMaxRatio)) issues.add(path + "." + name, "must be in [0.1, 10], got " + detail::formatNumber(r));
    if (st.clips < 0) issues.add(path + ".clips", "must be >= 0, got " + std::to_string(st.clips));
  }

  // A walk's pace: 10 to 400 steps a minute, 0.01 to 20 body scales a second, each range low <= high.
  static void check(const NeutralPace& p, detail::LoadIssues& issues) {
    if (!p.present) return;
    const struct {
      const char* name;
      double low, high, min, max;
    } ranges[] = {{"cadence", p.cadenceLow, p.cadenceHigh, 10.0, 400.0}, {"speed", p.speedLow, p.speedHigh, 0.01, 20.0}};
    for (const auto& r : ranges)
      if (!(r.low >= r.min && r.high <= r.max && r.low <= r.high))
        issues.add(std::string("neutral_pace.") + r.name, "needs " + detail::formatNumber(r.min) +
                                                              " <= low <= high <= " + detail::formatNumber(r.max) + ", got " +
                                                              detail::formatNumber(r.low) + " .. " + detail::formatNumber(r.high));
  }
};

inline Result<ExpressionLayer> ExpressionLayer::fromStyles(const std::array<ExpressionStyle, kLabelCount>& styles, double kernelWidth,
                                                           std::string_view sourceName, const NeutralPace& pace) {
  detail::LoadIssues issues{std::string(sourceName)};
  if (!(kernelWidth > 0.0 && kernelWidth <= 2.0)) issues.add("kernel_width", "must be in (0, 2], got " + detail::formatNumber(kernelWidth));
  for (std::size_t l = 0; l < kLabelCount; ++l) {
    if (!styles[l].present) continue;
    const std::string path = detail::joinPath("styles", kEmotionLabels[l].key);
    if (kEmotionLabels[l].key == "neutral") issues.add(path, "neutral is the reference: it carries no style");
    ExpressionLayerValidator::check(styles[l], path, issues);
  }
  ExpressionLayerValidator::check(pace, issues);
  if (!issues.ok()) return issues.toError();
  ExpressionLayer layer;
  layer.styles_ = styles;
  layer.kernelWidth_ = kernelWidth;
  layer.pace_ = pace;
  return layer;
}

}  // namespace eemc
