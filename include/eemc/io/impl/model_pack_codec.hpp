#pragma once
// Internal: the binary model pack's reader and writer, the same inline code in every file that
// includes it (the pack functions of io/model_pack.hpp and the JSON bundle reader, which takes a pack
// too). Layout, all little-endian:
//   header   "EEMCPACK", u32 version, u32 0, u64 payload size, u64 FNV-1a 64 of the payload
//   payload  the sections below, in this order; a string is u32 length + bytes, a flag one byte.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <eemc/core/lma_feature_set.hpp>
#include <eemc/io/impl/file_reader.hpp>
#include <eemc/io/impl/model_pack_format.hpp>
#include <eemc/io/impl/pack_bytes.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/models/expression_layer.hpp>
#include <eemc/models/impl/load_issues.hpp>
#include <eemc/models/model_bundle.hpp>

namespace eemc {

struct ModelPackCodec {
  using Node = GradientBoostedForest::Node;
  using Tree = GradientBoostedForest::Tree;
  static constexpr std::uint32_t kMaxMlpWidth = 1u << 16;
  static constexpr std::uint32_t kMaxMlpLayers = 1024;

  // ---- writing ----
  static void put(detail::PackWriter& w, const GradientBoostedForest& f) {
    w.size(f.featureCount_);
    w.size(f.maxDepth_);
    w.f32(f.baseScore_);
    w.str(f.objective_);
    for (std::size_t i = 0; i < 3; ++i) w.i32(i < f.version_.size() ? f.version_[i] : 0);
    w.size(f.trees_.size());
    for (const Tree& t : f.trees_) {
      w.u32(t.root);
      w.u32(t.depth);
    }
    w.size(f.nodes_.size());
    for (const Node& n : f.nodes_) {
      w.f32(n.threshold);
      w.u32(n.word);
    }
    for (float v : f.leafValues_) w.f32(v);
    w.str(f.role_);
  }
  static void put(detail::PackWriter& w, const Mlp& m) {
    w.size(m.inputSize_);
    w.size(m.layers_.size());
    for (const Mlp::Layer& l : m.layers_) {
      w.size(l.inputs);
      w.size(l.outputs);
      w.u8(static_cast<std::uint8_t>(l.activation));
      for (double v : l.weights) w.f64(v);
      for (double v : l.bias) w.f64(v);
    }
    const std::pair<const std::vector<double>*, const std::vector<double>*> scalers[] = {{&m.inMean_, &m.inStd_}, {&m.outMean_, &m.outStd_}};
    for (auto [mean, sd] : scalers) {
      w.u8(mean->empty() ? 0 : 1);
      for (double v : *mean) w.f64(v);
      for (double v : *sd) w.f64(v);
    }
  }
  static void put(detail::PackWriter& w, const ExpressionStyle& st) {
    w.u8(st.present ? 1 : 0);
    if (!st.present) return;
    w.i32(st.clips);
    for (const auto& segment : st.swing)
      for (const Vec3& v : segment) {
        w.f64(v.x);
        w.f64(v.y);
        w.f64(v.z);
      }
    for (double v : st.pelvisHeight) w.f64(v);
    for (double v : {st.stanceWidth, st.cadenceRatio, st.speedRatio, st.stepLengthRatio}) w.f64(v);
  }

  static std::string write(const ModelBundle& b) {
    detail::PackWriter w;
    w.str(kLmaFeatureSetVersion);
    w.size(kLmaFeatureCount);
    for (std::string_view name : kLmaFeatureNames) w.str(name);
    w.size(kEmotionLabels.size());
    for (const EmotionLabel& l : kEmotionLabels) {
      w.str(l.key);
      w.str(l.display);
      for (std::size_t a = 0; a < kPadAxes; ++a) w.f32(l.pad[a]);
    }
    const FeatureStandardiser& s = b.standardiser_;
    w.size(s.mean_.size());
    for (double v : s.mean_) w.f64(v);
    for (double v : s.scale_) w.f64(v);
    w.size(s.degenerate_.size());
    for (std::size_t i : s.degenerate_) w.size(i);
    w.i32(b.contextWindows_);
    for (const GradientBoostedForest& f : b.classifier_) put(w, f);
    w.size(b.latent_.size());
    for (const GradientBoostedForest& f : b.latent_) put(w, f);
    if (b.hasGenerator()) put(w, b.decoder_);
    w.size(b.direct_.size());
    for (const GradientBoostedForest& f : b.direct_) put(w, f);
    w.u8(b.expression_ ? 1 : 0);
    if (b.expression_) {
      w.f64(b.expression_->kernelWidth());
      for (std::size_t l = 0; l < kLabelCount; ++l) put(w, b.expression_->style(l));
      const NeutralPace& pace = b.expression_->neutralPace();
      w.u8(pace.present ? 1 : 0);
      if (pace.present)
        for (double v : {pace.cadenceLow, pace.cadenceHigh, pace.speedLow, pace.speedHigh}) w.f64(v);
    }
    w.str(b.provenance_.data);
    w.str(b.provenance_.created);
    w.str(b.provenance_.notes);
    w.size(b.provenance_.metrics.size());
    for (const auto& [name, value] : b.provenance_.metrics) {
      w.str(name);
      w.f64(value);
    }

    detail::PackWriter header;
    header.bytes().append(kModelPackMagic.data(), kModelPackMagic.size());
    header.u32(static_cast<std::uint32_t>(kModelPackVersion));
    header.u32(0);
    header.u64(w.bytes().size());
    header.u64(detail::packChecksum(std::as_bytes(std::span<const char>(w.bytes()))));
    return header.bytes() + w.bytes();
  }

  // ---- reading ----
  struct ReadContext {
    detail::PackReader& in;
    detail::LoadIssues& issues;
    std::vector<std::uint32_t> depth;  // scratch for the depth check, reused across forests
  };

  // Reads every array of the forest before validating it, so a bad forest leaves the reader at the next
  // section. Field names are only turned into text for an error message: reading allocates nothing else.
  static bool get(ReadContext& cx, const std::string& field, GradientBoostedForest& f) {
    detail::PackReader& in = cx.in;
    f.featureCount_ = in.u32(field);
    f.maxDepth_ = in.u32(field);
    f.baseScore_ = in.f32(field);
    f.objective_ = in.str(field);
    f.version_ = {in.i32(field), in.i32(field), in.i32(field)};
    // The runtime layouts themselves: a tree is two u32 (root, depth), a node a float and a u32.
    static_assert(sizeof(Tree) == 8 && sizeof(Node) == 8);
    const std::size_t treeCount = in.count(8, field);
    f.trees_.resize(treeCount);
    in.words(f.trees_.data(), treeCount, field);
    const std::size_t nodeCount = in.count(12, field);
    f.nodes_.resize(nodeCount);
    in.words(f.nodes_.data(), nodeCount, field);
    f.leafValues_.resize(nodeCount);
    in.words(f.leafValues_.data(), nodeCount, field);
    f.role_ = in.str(field);
    if (!in.ok()) return false;
    if (!validate(cx, field, f)) return false;
    // What the JSON loader checks of a bundle's forest, from the same rule: its role and its range.
    if (const std::string problem = ModelBundle::forestProblem(f, field); !problem.empty()) return cx.issues.add(field, problem), false;
    return true;
  }

  // Everything the branch-free walk relies on: each tree a contiguous run of nodes, every child after
  // its parent and inside its tree, every feature index inside the row, leaves marked as the walk
  // expects, and each tree's depth the longest path it has.
  static bool validate(ReadContext& cx, const std::string& field, const GradientBoostedForest& f) {
    detail::LoadIssues& issues = cx.issues;
    const std::size_t before = issues.count();
    if (f.featureCount_ < 1 || f.featureCount_ > GradientBoostedForest::kMaxFeatures)
      issues.add(field,
                 "feature count " + std::to_string(f.featureCount_) + " outside [1, " + std::to_string(GradientBoostedForest::kMaxFeatures) + "]");
    if (!std::isfinite(f.baseScore_)) issues.add(field, "base score is not finite");
    if (f.role_.size() > 64) issues.add(field, "role longer than 64 characters");
    if (!detail::isIdentityLinkObjective(f.objective_))
      issues.add(field, "objective " + quoted(f.objective_) + " is not an identity-link regression", ErrorCode::kUnsupported);
    if (issues.count() != before) return false;
    const std::size_t n = f.nodes_.size();
    cx.depth.assign(n, 0);
    std::uint32_t maxDepth = 0;
    for (std::size_t t = 0; t < f.trees_.size(); ++t) {
      const std::size_t begin = f.trees_[t].root;
      const std::size_t end = t + 1 < f.trees_.size() ? f.trees_[t + 1].root : n;
      // Later trees start where the one before ends (checked below as end > begin).
      if (t == 0 && begin != 0) {
        issues.add(field, "tree 0 starts at node " + std::to_string(begin) + ", not 0");
        return false;
      }
      if (end <= begin || end > n) {
        issues.add(field,
                   "tree " + std::to_string(t) + " spans nodes [" + std::to_string(begin) + ", " + std::to_string(end) + ") of " + std::to_string(n));
        return false;
      }
      for (std::size_t i = end; i-- > begin;) {
        const Node& node = f.nodes_[i];
        const std::uint32_t feature = node.word & GradientBoostedForest::kFeatureMask;
        const std::uint32_t offset = node.word >> GradientBoostedForest::kOffsetShift;
        auto bad = [&](const std::string& why) {
          issues.add(field, "tree " + std::to_string(t) + ", node " + std::to_string(i) + ": " + why);
          return false;
        };
        if (feature >= f.featureCount_)
          return bad("feature " + std::to_string(feature) + " outside the " + std::to_string(f.featureCount_) + " features");
        if (!std::isfinite(f.leafValues_[i])) return bad("value is not finite");
        if (offset == 0) {
          if (node.threshold != std::numeric_limits<float>::infinity()) return bad("a leaf's threshold must be +inf");
          continue;
        }
        if (!std::isfinite(node.threshold)) return bad("split threshold is not finite");
        const std::size_t left = i + offset;
        if (left + 1 >= end)
          return bad("children " + std::to_string(left) + ", " + std::to_string(left + 1) + " lie outside the tree's nodes [" +
                     std::to_string(begin) + ", " + std::to_string(end) + ")");
        cx.depth[i] = 1 + std::max(cx.depth[left], cx.depth[left + 1]);
      }
      if (f.trees_[t].depth != cx.depth[begin])
        return issues.add(field, "tree " + std::to_string(t) + " says depth " + std::to_string(f.trees_[t].depth) + ", its longest path has " +
                                     std::to_string(cx.depth[begin])),
               false;
      maxDepth = std::max(maxDepth, cx.depth[begin]);
    }
    if (f.maxDepth_ != maxDepth)
      return issues.add(field, "says maximum depth " + std::to_string(f.maxDepth_) + ", its trees reach " + std::to_string(maxDepth)), false;
    if (!(f.outputBound() <= GradientBoostedForest::kMaxOutputBound))
      return issues.add(field, "the base score and the largest leaves add up to more than 1e30: a prediction could overflow"), false;
    return true;
  }

  static bool get(ReadContext& cx, const std::string& field, Mlp& m) {
    detail::PackReader& in = cx.in;
    detail::LoadIssues& issues = cx.issues;
    m.inputSize_ = in.u32(field + ".input_size");
    const std::uint32_t layers = in.u32(field + ".layers");
    if (!in.ok()) return false;
    if (m.inputSize_ < 1 || m.inputSize_ > kMaxMlpWidth)
      return issues.add(field + ".input_size", "outside [1, 65536]: " + std::to_string(m.inputSize_)), false;
    if (layers < 1 || layers > kMaxMlpLayers) return issues.add(field + ".layers", "outside [1, 1024]: " + std::to_string(layers)), false;
    std::size_t width = m.inputSize_;
    m.maxWidth_ = width;
    m.layers_.resize(layers);
    for (std::size_t l = 0; l < layers; ++l) {
      Mlp::Layer& layer = m.layers_[l];
      layer.inputs = in.u32(field);
      layer.outputs = in.u32(field);
      const std::uint8_t activation = in.u8(field);
      if (!in.ok()) return false;
      const std::string lp = detail::indexPath(field + ".layers", l);
      if (layer.inputs != width)
        return issues.add(lp, "takes " + std::to_string(layer.inputs) + " inputs, the layer before gives " + std::to_string(width)), false;
      if (layer.outputs < 1 || layer.outputs > kMaxMlpWidth)
        return issues.add(lp, "outputs outside [1, 65536]: " + std::to_string(layer.outputs)), false;
      if (activation > static_cast<std::uint8_t>(MlpActivation::kSigmoid))
        return issues.add(lp + ".activation", "unknown activation " + std::to_string(activation)), false;
      layer.activation = static_cast<MlpActivation>(activation);
      if (!doubles(in, layer.outputs * layer.inputs, lp + ".weights", layer.weights) || !doubles(in, layer.outputs, lp + ".bias", layer.bias))
        return false;
      if (!allFinite(layer.weights) || !allFinite(layer.bias)) return issues.add(lp, "weights and biases must be finite"), false;
      width = layer.outputs;
      m.maxWidth_ = std::max(m.maxWidth_, width);
    }
    return scaler(cx, field + ".input_standardiser", m.inputSize_, m.inMean_, m.inStd_) &&
           scaler(cx, field + ".output_destandardiser", width, m.outMean_, m.outStd_);
  }

  static bool doubles(detail::PackReader& in, std::size_t n, const std::string& field, std::vector<double>& out) {
    if (n > in.remaining() / 8) {
      in.fail(field, "needs " + std::to_string(n) + " values, more than the file holds (truncated)");
      return false;
    }
    out.resize(n);
    for (double& v : out) v = in.f64(field);
    return in.ok();
  }
  static bool allFinite(const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  }
  static bool scaler(ReadContext& cx, const std::string& field, std::size_t n, std::vector<double>& mean, std::vector<double>& sd) {
    const std::uint8_t present = cx.in.u8(field);
    if (!cx.in.ok()) return false;
    if (present == 0) return true;
    if (!doubles(cx.in, n, field + ".mean", mean) || !doubles(cx.in, n, field + ".std", sd)) return false;
    if (!allFinite(mean) || !std::all_of(sd.begin(), sd.end(), [](double x) { return std::isfinite(x) && x > 0.0; }))
      return cx.issues.add(field, "means must be finite and stds finite and positive"), false;
    return true;
  }

  static ExpressionStyle style(detail::PackReader& in, std::string_view field) {
    ExpressionStyle st;
    st.present = in.u8(field) != 0;
    if (!st.present) return st;
    st.clips = in.i32(field);
    for (auto& segment : st.swing)
      for (Vec3& v : segment) {
        v.x = in.f64(field);
        v.y = in.f64(field);
        v.z = in.f64(field);
      }
    for (double& v : st.pelvisHeight) v = in.f64(field);
    for (double* v : {&st.stanceWidth, &st.cadenceRatio, &st.speedRatio, &st.stepLengthRatio}) *v = in.f64(field);
    return st;
  }

  static std::string quoted(std::string_view text) {
    std::string out(1, '\'');
    out += detail::excerpt(text);
    out += '\'';
    return out;
  }

  // The feature set and the label table must be this library's.
  static void checkTables(detail::PackReader& in, detail::LoadIssues& issues) {
    const std::string version = in.str("feature_set.version");
    const std::size_t names = in.count(4, "feature_set.names");
    std::vector<std::string> got(names);
    for (std::string& s : got) s = in.str("feature_set.names");
    if (!in.ok()) return;
    if (version != kLmaFeatureSetVersion)
      issues.add("feature_set.version",
                 "models were trained on feature set " + quoted(version) + ", this library computes " + quoted(kLmaFeatureSetVersion));
    if (got.size() != kLmaFeatureCount) {
      issues.add("feature_set.names", std::to_string(got.size()) + " names, expected " + std::to_string(kLmaFeatureCount));
    } else {
      for (std::size_t i = 0; i < kLmaFeatureCount; ++i)
        if (got[i] != kLmaFeatureNames[i])
          issues.add(detail::indexPath("feature_set.names", i), quoted(got[i]) + ", expected " + quoted(kLmaFeatureNames[i]));
    }
    const std::size_t labels = in.count(12, "labels");
    if (labels != kEmotionLabels.size() && in.ok())
      issues.add("labels", std::to_string(labels) + " labels, this library has " + std::to_string(kEmotionLabels.size()));
    for (std::size_t i = 0; i < labels && in.ok(); ++i) {
      const std::string key = in.str("labels"), display = in.str("labels");
      const float pad[3] = {in.f32("labels"), in.f32("labels"), in.f32("labels")};
      if (!in.ok() || i >= kEmotionLabels.size()) continue;
      const EmotionLabel& want = kEmotionLabels[i];
      if (key != want.key || display != want.display || pad[0] != want.pad.p || pad[1] != want.pad.a || pad[2] != want.pad.d)
        issues.add(detail::indexPath("labels", i),
                   quoted(key) + " differs from this library's label " + quoted(want.key) + " (key, display name or PAD)");
    }
  }

  // The header (the first bytes of a pack of `totalBytes`): magic, version and a payload size that is
  // the rest of the file. Checked before anything else is read, so a damaged or foreign file of any
  // size costs nothing more. Returns the checksum the header declares.
  static Result<std::uint64_t> header(std::span<const std::byte> head, std::uint64_t totalBytes, const std::string& src) {
    auto parseError = [&](const std::string& why) -> Result<std::uint64_t> { return makeError(ErrorCode::kParseError, src + ": " + why); };
    const std::size_t magic = kModelPackMagic.size();
    if (totalBytes < detail::kPackHeaderBytes || head.size() < detail::kPackHeaderBytes) {
      const bool prefix = head.empty() || std::memcmp(head.data(), kModelPackMagic.data(), std::min(head.size(), magic)) == 0;
      return parseError("too short for a model pack (" + std::to_string(totalBytes) + " bytes" +
                        (totalBytes == 0 ? ", empty"
                         : prefix        ? ", the start of one"
                                         : ", and no EEMCPACK magic") +
                        ")");
    }
    if (std::memcmp(head.data(), kModelPackMagic.data(), magic) != 0) return parseError("not a model pack (no EEMCPACK magic)");
    detail::PackReader in(head.subspan(magic, detail::kPackHeaderBytes - magic), magic);
    const std::uint32_t version = in.u32("version");
    (void)in.u32("reserved");
    const std::uint64_t payloadBytes = in.u64("payload size");
    const std::uint64_t checksum = in.u64("checksum");
    if (version != static_cast<std::uint32_t>(kModelPackVersion))
      return makeError(ErrorCode::kUnsupported, src + ": pack version " + std::to_string(version) + " (this library reads " +
                                                    std::to_string(kModelPackVersion) + "; `eemc pack` writes it from the JSON bundle)");
    const std::uint64_t payload = totalBytes - detail::kPackHeaderBytes;
    if (payloadBytes != payload)
      return parseError("the header says " + std::to_string(payloadBytes) + " payload bytes, the file has " + std::to_string(payload) +
                        (payloadBytes > payload ? " (truncated)" : ""));
    return checksum;
  }

  // The standardiser: one mean and scale per feature and the degenerate features' indices.
  static void readStandardiser(detail::PackReader& in, detail::LoadIssues& issues, ModelBundle& b) {
    const std::size_t n = in.count(16, "standardiser");
    if (in.ok() && n != kLmaFeatureCount) issues.add("standardiser", std::to_string(n) + " features, expected " + std::to_string(kLmaFeatureCount));
    std::vector<double> mean, scale;
    doubles(in, n, "standardiser.mean", mean);
    doubles(in, n, "standardiser.scale", scale);
    std::vector<std::size_t> degenerate(in.count(4, "standardiser.degenerate"));
    for (std::size_t& i : degenerate) i = in.u32("standardiser.degenerate");
    if (!in.ok() || n != kLmaFeatureCount) return;
    if (!allFinite(mean) || !std::all_of(scale.begin(), scale.end(), [](double x) { return std::isfinite(x) && x > 0.0; })) {
      issues.add("standardiser", "means must be finite and scales finite and positive");
      return;
    }
    // The rule the JSON loader applies to a std: a scale it would have guarded is not one to use.
    auto st = FeatureStandardiser::fromScales(std::move(mean), std::move(scale), std::move(degenerate));
    if (st)
      b.standardiser_ = std::move(st).value();
    else
      issues.add("standardiser", st.error().message);
  }

  // A forest at `field` taking `inputs` features (nothing is read once the reader has failed).
  static void readForest(ReadContext& cx, const std::string& field, GradientBoostedForest& f, std::size_t inputs) {
    if (!cx.in.ok() || !get(cx, field, f)) return;
    if (f.featureCount() != inputs) cx.issues.add(field, std::to_string(f.featureCount()) + " input features, expected " + std::to_string(inputs));
  }

  // The classifier's context windows and its three axis forests.
  static void readClassifier(ReadContext& cx, ModelBundle& b) {
    b.contextWindows_ = cx.in.i32("classifier_context.windows");
    if (cx.in.ok() && (b.contextWindows_ < 0 || b.contextWindows_ > 600))
      cx.issues.add("classifier_context.windows", "must be in [0, 600], got " + std::to_string(b.contextWindows_));
    const std::size_t classifierInputs = b.contextWindows_ > 0 ? 2 * kLmaFeatureCount : kLmaFeatureCount;
    const char* axes[3] = {"classifier.pleasure", "classifier.arousal", "classifier.dominance"};
    for (std::size_t a = 0; a < 3; ++a) readForest(cx, axes[a], b.classifier_[a], classifierInputs);
  }

  // The latent forests and their decoder, then the direct forests. False when a decoder with a bad
  // shape ends the read (it cannot be read past).
  static bool readGenerator(ReadContext& cx, ModelBundle& b) {
    detail::PackReader& in = cx.in;
    detail::LoadIssues& issues = cx.issues;
    const std::size_t latent = in.count(12, "generator.latent_forests");
    if (latent > 1024) issues.add("generator.latent_forests", std::to_string(latent) + " forests, at most 1024");
    b.latent_.resize(latent);
    for (std::size_t k = 0; k < b.latent_.size(); ++k) readForest(cx, detail::indexPath("generator.latent_forests", k), b.latent_[k], kPadAxes);
    if (!b.latent_.empty() && in.ok()) {
      if (!get(cx, "generator.decoder", b.decoder_)) return false;
      if (b.decoder_.inputSize() != b.latent_.size() || b.decoder_.outputSize() != kLmaFeatureCount)
        issues.add("generator.decoder", "maps " + std::to_string(b.decoder_.inputSize()) + " -> " + std::to_string(b.decoder_.outputSize()) +
                                            ", expected " + std::to_string(b.latent_.size()) + " -> " + std::to_string(kLmaFeatureCount));
    }
    const std::size_t direct = in.count(12, "generator.direct_forests");
    if (in.ok() && direct != 0 && direct != kLmaFeatureCount)
      issues.add("generator.direct_forests",
                 std::to_string(direct) + " forests, expected none or one per feature (" + std::to_string(kLmaFeatureCount) + ")");
    b.direct_.resize(direct);
    for (std::size_t k = 0; k < b.direct_.size(); ++k) readForest(cx, detail::indexPath("generator.direct_forests", k), b.direct_[k], kPadAxes);
    return true;
  }

  // The expression layer, when the pack has one: its kernel width and one style per label.
  static void readExpression(detail::PackReader& in, detail::LoadIssues& issues, const std::string& src, ModelBundle& b) {
    if (!in.ok() || in.u8("expression") == 0) return;
    const double kernelWidth = in.f64("expression.kernel_width");
    std::array<ExpressionStyle, kLabelCount> styles;
    for (std::size_t l = 0; l < kLabelCount; ++l) styles[l] = style(in, "expression.styles");
    NeutralPace pace;
    pace.present = in.u8("expression.neutral_pace") != 0;
    if (pace.present)
      for (double* v : {&pace.cadenceLow, &pace.cadenceHigh, &pace.speedLow, &pace.speedHigh}) *v = in.f64("expression.neutral_pace");
    if (!in.ok()) return;
    auto layer = ExpressionLayer::fromStyles(styles, kernelWidth, src + ": expression", pace);
    if (layer)
      b.expression_ = std::move(layer).value();
    else
      issues.addRaw(layer.error().message, layer.error().code);
  }

  static void readProvenance(detail::PackReader& in, BundleProvenance& p) {
    p.data = in.str("provenance.data");
    p.created = in.str("provenance.created");
    p.notes = in.str("provenance.notes");
    const std::size_t metrics = in.count(12, "provenance.metrics");
    p.metrics.resize(metrics);
    for (auto& [name, value] : p.metrics) {
      name = in.str("provenance.metrics");
      value = in.f64("provenance.metrics");
    }
  }

  static Result<ModelBundle> read(std::span<const std::byte> bytes, std::string_view source) {
    const std::string src(source);
    auto parseError = [&](const std::string& why) -> Result<ModelBundle> { return makeError(ErrorCode::kParseError, src + ": " + why); };
    auto checksum = header(bytes.first(std::min(bytes.size(), detail::kPackHeaderBytes)), bytes.size(), src);
    if (!checksum) return checksum.error();
    const std::span<const std::byte> payload = bytes.subspan(detail::kPackHeaderBytes);
    if (detail::packChecksum(payload) != *checksum) return parseError("checksum mismatch: the file is damaged");

    detail::PackReader in(payload, detail::kPackHeaderBytes);
    detail::LoadIssues issues(src);
    ReadContext cx{in, issues, {}};
    ModelBundle b;
    b.source_ = src;
    // Every section is read whatever was wrong before it, so each problem is reported where it is.
    checkTables(in, issues);
    readStandardiser(in, issues, b);
    readClassifier(cx, b);
    if (!readGenerator(cx, b)) return in.ok() ? Result<ModelBundle>(issues.toError()) : parseError(in.truncation());
    readExpression(in, issues, src, b);
    readProvenance(in, b.provenance_);
    if (!in.ok()) return parseError(in.truncation());
    if (!in.atEnd()) return parseError(std::to_string(in.remaining()) + " bytes after the last section");
    if (!issues.ok()) return issues.toError();
    return b;
  }
};

namespace detail {

// A pack file: the size and the header are checked before the file is mapped, so a huge or damaged
// file is refused without reading it. `src` opens every error message.
inline Result<ModelBundle> loadModelPackFile(const std::filesystem::path& path, std::uintmax_t maxBytes, const std::string& src) {
  auto file = FileBytes::open(path, maxBytes, kPackHeaderBytes, [&](std::span<const std::byte> head, std::uintmax_t size) {
    auto checksum = ModelPackCodec::header(head, size, src);
    return checksum ? Status{} : Status(checksum.error());
  });
  if (!file) return file.error();
  return ModelPackCodec::read(file->bytes(), src);
}

inline bool startsWithPackMagic(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  return in.read(magic, sizeof magic) && std::string_view(magic, sizeof magic) == kModelPackMagic;
}

}  // namespace detail

}  // namespace eemc
