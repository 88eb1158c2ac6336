#pragma once
// Bodies of the eemc-mlp JSON reader (included by io/mlp_json.hpp).
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <eemc/io/impl/json_reader.hpp>
#include <eemc/models/mlp.hpp>

namespace eemc {

struct MlpBuilder {
  using Json = detail::Json;
  static constexpr std::int64_t kMaxWidth = 1 << 16;

  static bool activationFrom(std::string_view s, MlpActivation& out) {
    if (s == "identity" || s == "linear")
      out = MlpActivation::kIdentity;
    else if (s == "relu")
      out = MlpActivation::kRelu;
    else if (s == "tanh")
      out = MlpActivation::kTanh;
    else if (s == "sigmoid" || s == "logistic")
      out = MlpActivation::kSigmoid;
    else
      return false;
    return true;
  }

  // {"mean": [...], "std": [...]} of the given size; std must be positive (a zero std cannot be undone).
  static bool scaler(const Json& parent, const std::string& path, const char* key, std::size_t size, std::vector<double>& mean,
                     std::vector<double>& stdev, detail::LoadIssues& issues) {
    const Json* s = detail::member(parent, path, key, issues, false);
    if (!s) return issues.ok();
    const std::string sp = detail::joinPath(path, key);
    std::vector<double> m, d;
    const Json* mj = detail::member(*s, sp, "mean", issues);
    const Json* dj = detail::member(*s, sp, "std", issues);
    if (!mj || !dj) return false;
    if (!detail::asDoubleArray(*mj, sp + ".mean", m, issues) || !detail::asDoubleArray(*dj, sp + ".std", d, issues)) {
      return false;
    }
    if (m.size() != size || d.size() != size) {
      issues.add(sp, "mean has " + std::to_string(m.size()) + " and std " + std::to_string(d.size()) + " entries, expected " + std::to_string(size));
      return false;
    }
    for (std::size_t i = 0; i < size; ++i) {
      if (!(d[i] > 0.0)) {
        issues.add(detail::indexPath(sp + ".std", i), "must be positive, got " + detail::formatNumber(d[i]));
        return false;
      }
    }
    mean = std::move(m);
    stdev = std::move(d);
    return true;
  }

  // "format", "format_version" and "input_size"; sets the input width.
  static bool header(const Json& root, Mlp& mlp, detail::LoadIssues& issues) {
    using namespace detail;
    const Json* format = member(root, "", "format", issues);
    std::string fmt;
    if (!format || !asString(*format, "format", fmt, issues)) return false;
    if (fmt != "eemc-mlp") {
      issues.add("format", "expected \"eemc-mlp\", got \"" + fmt.substr(0, 40) + "\"", ErrorCode::kUnsupported);
      return false;
    }
    std::int64_t version = 0;
    const Json* fv = member(root, "", "format_version", issues);
    if (!fv || !asInt(*fv, "format_version", version, issues)) return false;
    if (version != 1) {
      issues.add("format_version", "unsupported version " + std::to_string(version) + " (this library reads 1)", ErrorCode::kUnsupported);
      return false;
    }
    std::int64_t inputSize = 0;
    const Json* is = member(root, "", "input_size", issues);
    if (!is || !asInt(*is, "input_size", inputSize, issues)) return false;
    if (inputSize < 1 || inputSize > kMaxWidth) {
      issues.add("input_size", "must be in [1, 65536], got " + std::to_string(inputSize));
      return false;
    }
    mlp.inputSize_ = static_cast<std::size_t>(inputSize);
    mlp.maxWidth_ = mlp.inputSize_;
    return true;
  }

  // The weights' shape: 1 to 65536 rows, one per bias entry, each `width` columns. Shapes first, so a
  // declared input_size alone never sizes an allocation.
  static bool weightShape(const Json& w, const std::string& lp, std::size_t l, std::size_t width, std::size_t biasSize, detail::LoadIssues& issues) {
    using namespace detail;
    if (!asArray(w, lp + ".weights", issues)) return false;
    const std::size_t out = w.size();
    if (out < 1 || out > static_cast<std::size_t>(kMaxWidth)) {
      issues.add(lp + ".weights", "needs 1 to 65536 rows (one per output), got " + std::to_string(out));
      return false;
    }
    if (biasSize != out) {
      issues.add(lp + ".bias", "has " + std::to_string(biasSize) + " entries, weights have " + std::to_string(out) + " rows");
      return false;
    }
    for (std::size_t r = 0; r < out; ++r) {
      const std::string rp = indexPath(lp + ".weights", r);
      if (!asArray(w[r], rp, issues)) return false;
      if (w[r].size() != width) {
        issues.add(rp, "has " + std::to_string(w[r].size()) + " columns, the layer input has " + std::to_string(width) +
                           (l == 0 ? " (input_size)" : " (previous layer's outputs)"));
        return false;
      }
    }
    return true;
  }

  // Layer l, which takes `width` inputs.
  static bool readLayer(const Json& lj, std::size_t l, std::size_t width, Mlp::Layer& layer, detail::LoadIssues& issues) {
    using namespace detail;
    const std::string lp = indexPath("layers", l);
    const Json* w = member(lj, lp, "weights", issues);
    const Json* b = member(lj, lp, "bias", issues);
    const Json* a = member(lj, lp, "activation", issues);
    if (!w || !b || !a) return false;
    std::string act;
    if (!asString(*a, lp + ".activation", act, issues)) return false;
    if (!activationFrom(act, layer.activation)) {
      issues.add(lp + ".activation", "unknown activation '" + act.substr(0, 40) + "' (relu, tanh, sigmoid, logistic, identity, linear)",
                 ErrorCode::kUnsupported);
      return false;
    }
    std::vector<double> bias;
    if (!asDoubleArray(*b, lp + ".bias", bias, issues)) return false;
    if (!weightShape(*w, lp, l, width, bias.size(), issues)) return false;
    const std::size_t out = w->size();
    layer.inputs = width;
    layer.outputs = out;
    layer.weights.resize(out * width);
    std::vector<double> row;
    for (std::size_t r = 0; r < out; ++r) {
      const std::string rp = indexPath(lp + ".weights", r);
      if (!asDoubleArray((*w)[r], rp, row, issues)) return false;
      for (std::size_t c = 0; c < width; ++c) {
        layer.weights[r * width + c] = row[c];
      }
    }
    layer.bias = std::move(bias);
    return true;
  }

  static Result<Mlp> build(const Json& root, detail::LoadIssues& issues) {
    using namespace detail;
    Mlp mlp;
    auto failed = [&]() -> Result<Mlp> { return issues.toError(); };
    if (!header(root, mlp, issues)) return failed();
    const Json* layers = member(root, "", "layers", issues);
    if (!layers || !asArray(*layers, "layers", issues)) return failed();
    if (layers->empty()) {
      issues.add("layers", "needs at least one layer");
      return failed();
    }
    std::size_t width = mlp.inputSize_;
    for (std::size_t l = 0; l < layers->size(); ++l) {
      Mlp::Layer layer;
      if (!readLayer((*layers)[l], l, width, layer, issues)) return failed();
      width = layer.outputs;
      mlp.maxWidth_ = std::max(mlp.maxWidth_, width);
      mlp.layers_.push_back(std::move(layer));
    }
    if (!scaler(root, "", "input_standardiser", mlp.inputSize_, mlp.inMean_, mlp.inStd_, issues) ||
        !scaler(root, "", "output_destandardiser", width, mlp.outMean_, mlp.outStd_, issues)) {
      return failed();
    }
    return mlp;
  }
};

inline Result<Mlp> parseMlp(std::string_view jsonText, std::string_view sourceName) {
  auto root = detail::parseJson(jsonText, sourceName, detail::JsonNumbers::kFloat64);
  if (!root) return root.error();
  detail::LoadIssues issues{std::string(sourceName)};
  return MlpBuilder::build(*root, issues);
}

inline Result<Mlp> loadMlp(const std::filesystem::path& path) {
  auto text = detail::readTextFile(path);
  if (!text) return text.error();
  return parseMlp(*text, path.string());
}

}  // namespace eemc
