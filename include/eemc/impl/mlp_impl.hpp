#pragma once
// Loader and evaluator bodies of Mlp (included by mlp.hpp).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <eemc/impl/json_reader.hpp>
#include <eemc/mlp.hpp>

namespace eemc {

inline const char* toString(MlpActivation a) {
  switch (a) {
    case MlpActivation::kIdentity: return "identity";
    case MlpActivation::kRelu: return "relu";
    case MlpActivation::kTanh: return "tanh";
    case MlpActivation::kSigmoid: return "sigmoid";
  }
  return "identity";
}

struct MlpBuilder {
  using Json = detail::Json;
  static constexpr std::int64_t kMaxWidth = 1 << 16;

  static bool activationFrom(std::string_view s, MlpActivation& out) {
    if (s == "identity" || s == "linear") out = MlpActivation::kIdentity;
    else if (s == "relu") out = MlpActivation::kRelu;
    else if (s == "tanh") out = MlpActivation::kTanh;
    else if (s == "sigmoid" || s == "logistic") out = MlpActivation::kSigmoid;
    else return false;
    return true;
  }

  // {"mean": [...], "std": [...]} of the given size; std must be positive (a zero std cannot be undone).
  static bool scaler(const Json& parent, const std::string& path, const char* key, std::size_t size,
                     Eigen::VectorXd& mean, Eigen::VectorXd& stdev, detail::JsonIssues& issues) {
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
      issues.add(sp, "mean has " + std::to_string(m.size()) + " and std " + std::to_string(d.size()) +
                         " entries, expected " + std::to_string(size));
      return false;
    }
    for (std::size_t i = 0; i < size; ++i) {
      if (!(d[i] > 0.0)) {
        issues.add(detail::indexPath(sp + ".std", i), "must be positive, got " + detail::formatNumber(d[i]));
        return false;
      }
    }
    mean = Eigen::Map<const Eigen::VectorXd>(m.data(), static_cast<Eigen::Index>(size));
    stdev = Eigen::Map<const Eigen::VectorXd>(d.data(), static_cast<Eigen::Index>(size));
    return true;
  }

  static Result<Mlp> build(const Json& root, detail::JsonIssues& issues) {
    using namespace detail;
    Mlp mlp;
    auto failed = [&]() -> Result<Mlp> { return issues.toError(); };

    const Json* format = member(root, "", "format", issues);
    std::string fmt;
    if (!format || !asString(*format, "format", fmt, issues)) return failed();
    if (fmt != "eemc-mlp") {
      issues.add("format", "expected \"eemc-mlp\", got \"" + fmt.substr(0, 40) + "\"", ErrorCode::kUnsupported);
      return failed();
    }
    std::int64_t version = 0;
    const Json* fv = member(root, "", "format_version", issues);
    if (!fv || !asInt(*fv, "format_version", version, issues)) return failed();
    if (version != 1) {
      issues.add("format_version", "unsupported version " + std::to_string(version) + " (this library reads 1)",
                 ErrorCode::kUnsupported);
      return failed();
    }
    std::int64_t inputSize = 0;
    const Json* is = member(root, "", "input_size", issues);
    if (!is || !asInt(*is, "input_size", inputSize, issues)) return failed();
    if (inputSize < 1 || inputSize > kMaxWidth) {
      issues.add("input_size", "must be in [1, 65536], got " + std::to_string(inputSize));
      return failed();
    }
    mlp.inputSize_ = static_cast<std::size_t>(inputSize);
    mlp.maxWidth_ = mlp.inputSize_;

    const Json* layers = member(root, "", "layers", issues);
    if (!layers || !asArray(*layers, "layers", issues)) return failed();
    if (layers->empty()) {
      issues.add("layers", "needs at least one layer");
      return failed();
    }
    std::size_t width = mlp.inputSize_;
    for (std::size_t l = 0; l < layers->size(); ++l) {
      const std::string lp = indexPath("layers", l);
      const Json& lj = (*layers)[l];
      const Json* w = member(lj, lp, "weights", issues);
      const Json* b = member(lj, lp, "bias", issues);
      const Json* a = member(lj, lp, "activation", issues);
      if (!w || !b || !a) return failed();
      std::string act;
      Mlp::Layer layer;
      if (!asString(*a, lp + ".activation", act, issues)) return failed();
      if (!activationFrom(act, layer.activation)) {
        issues.add(lp + ".activation", "unknown activation '" + act.substr(0, 40) +
                                           "' (relu, tanh, sigmoid, logistic, identity, linear)",
                   ErrorCode::kUnsupported);
        return failed();
      }
      std::vector<double> bias;
      if (!asDoubleArray(*b, lp + ".bias", bias, issues)) return failed();
      if (!asArray(*w, lp + ".weights", issues)) return failed();
      const std::size_t out = w->size();
      if (out < 1 || out > static_cast<std::size_t>(kMaxWidth)) {
        issues.add(lp + ".weights", "needs 1 to 65536 rows (one per output), got " + std::to_string(out));
        return failed();
      }
      if (bias.size() != out) {
        issues.add(lp + ".bias", "has " + std::to_string(bias.size()) + " entries, weights have " +
                                     std::to_string(out) + " rows");
        return failed();
      }
      // Shapes first, so a declared input_size alone never sizes an allocation.
      for (std::size_t r = 0; r < out; ++r) {
        const std::string rp = indexPath(lp + ".weights", r);
        if (!asArray((*w)[r], rp, issues)) return failed();
        if ((*w)[r].size() != width) {
          issues.add(rp, "has " + std::to_string((*w)[r].size()) + " columns, the layer input has " +
                             std::to_string(width) + (l == 0 ? " (input_size)" : " (previous layer's outputs)"));
          return failed();
        }
      }
      layer.weights.resize(static_cast<Eigen::Index>(out), static_cast<Eigen::Index>(width));
      std::vector<double> row;
      for (std::size_t r = 0; r < out; ++r) {
        const std::string rp = indexPath(lp + ".weights", r);
        if (!asDoubleArray((*w)[r], rp, row, issues)) return failed();
        for (std::size_t c = 0; c < width; ++c) {
          layer.weights(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = row[c];
        }
      }
      layer.bias = Eigen::Map<const Eigen::VectorXd>(bias.data(), static_cast<Eigen::Index>(out));
      width = out;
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

inline Result<Mlp> Mlp::parse(std::string_view jsonText, std::string_view sourceName) {
  auto root = detail::parseJson(jsonText, sourceName, detail::JsonNumbers::kFloat64);
  if (!root) return root.error();
  detail::JsonIssues issues{std::string(sourceName)};
  return MlpBuilder::build(*root, issues);
}

inline Result<Mlp> Mlp::loadFile(const std::filesystem::path& path) {
  auto text = detail::readTextFile(path);
  if (!text) return text.error();
  return parse(*text, path.string());
}

template <class In, class Out>
Status Mlp::run(std::span<const In> in, std::span<Out> out, Workspace& ws) const {
  if (in.size() != inputSize_ || out.size() != outputSize()) {
    return makeError(ErrorCode::kInvalidArgument, "Mlp::predict: got " + std::to_string(in.size()) + " inputs and " +
                                                      std::to_string(out.size()) + " outputs, the model has " +
                                                      std::to_string(inputSize_) + " and " + std::to_string(outputSize()));
  }
  if (ws.capacity() < maxWidth_) {
    return makeError(ErrorCode::kInvalidArgument, "Mlp::predict: workspace too small (use makeWorkspace())");
  }
  using Vec = Eigen::Map<Eigen::VectorXd>;
  double* cur = ws.a_.data();
  double* nxt = ws.b_.data();
  const auto n0 = static_cast<Eigen::Index>(inputSize_);
  Vec x(cur, n0);
  for (Eigen::Index i = 0; i < n0; ++i) x[i] = static_cast<double>(in[static_cast<std::size_t>(i)]);
  if (hasInputStandardiser()) x = (x - inMean_).cwiseQuotient(inStd_);
  Eigen::Index width = n0;
  for (const Layer& layer : layers_) {
    const Eigen::Index w = layer.weights.rows();
    Vec src(cur, width);
    Vec dst(nxt, w);
    // noalias: the product goes straight into the workspace, no temporary.
    dst.noalias() = layer.weights * src;
    dst += layer.bias;
    // Checked before the activation: tanh or a sigmoid would hide an overflow behind a saturated, finite value.
    if (!dst.allFinite())
      return makeError(ErrorCode::kInvalidArgument, "Mlp::predict: layer " + std::to_string(&layer - layers_.data()) +
                                                        " overflows (non-finite values; the model's weights or the inputs are too large)");
    switch (layer.activation) {
      case MlpActivation::kIdentity: break;
      case MlpActivation::kRelu: dst = dst.cwiseMax(0.0); break;
      case MlpActivation::kTanh: dst = dst.array().tanh().matrix(); break;
      case MlpActivation::kSigmoid:
        for (Eigen::Index i = 0; i < w; ++i) dst[i] = 1.0 / (1.0 + std::exp(-dst[i]));
        break;
    }
    std::swap(cur, nxt);
    width = w;
  }
  Vec y(cur, width);
  if (hasOutputDestandardiser()) y = y.cwiseProduct(outStd_) + outMean_;
  if (!y.allFinite()) return makeError(ErrorCode::kInvalidArgument, "Mlp::predict: the output is not finite");
  for (Eigen::Index i = 0; i < width; ++i) out[static_cast<std::size_t>(i)] = static_cast<Out>(y[i]);
  return Status::success();
}

inline Status Mlp::predict(std::span<const double> in, std::span<double> out, Workspace& ws) const {
  return run(in, out, ws);
}

inline Status Mlp::predict(std::span<const float> in, std::span<float> out, Workspace& ws) const {
  return run(in, out, ws);
}

}  // namespace eemc
