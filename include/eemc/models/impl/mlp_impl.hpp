#pragma once
// Evaluator bodies of Mlp (included by mlp.hpp).
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include <eemc/models/mlp.hpp>

namespace eemc {

inline const char* toString(MlpActivation a) {
  switch (a) {
    case MlpActivation::kIdentity:
      return "identity";
    case MlpActivation::kRelu:
      return "relu";
    case MlpActivation::kTanh:
      return "tanh";
    case MlpActivation::kSigmoid:
      return "sigmoid";
  }
  return "identity";
}

template <class In, class Out>
Status Mlp::run(std::span<const In> in, std::span<Out> out, Workspace& ws) const {
  if (in.size() != inputSize_ || out.size() != outputSize()) {
    return makeError(ErrorCode::kInvalidArgument, "Mlp::predict: got " + std::to_string(in.size()) + " inputs and " + std::to_string(out.size()) +
                                                      " outputs, the model has " + std::to_string(inputSize_) + " and " +
                                                      std::to_string(outputSize()));
  }
  if (ws.capacity() < maxWidth_) {
    return makeError(ErrorCode::kInvalidArgument, "Mlp::predict: workspace too small (use makeWorkspace())");
  }
  double* cur = ws.a_.data();
  double* nxt = ws.b_.data();
  for (std::size_t i = 0; i < inputSize_; ++i) {
    cur[i] = static_cast<double>(in[i]);
    if (hasInputStandardiser()) cur[i] = (cur[i] - inMean_[i]) / inStd_[i];
  }
  std::size_t width = inputSize_;
  for (const Layer& layer : layers_) {
    bool finite = true;
    for (std::size_t r = 0; r < layer.outputs; ++r) {
      const double* w = layer.weights.data() + r * layer.inputs;
      double sum = 0.0;
      for (std::size_t c = 0; c < layer.inputs; ++c) sum += w[c] * cur[c];
      sum += layer.bias[r];
      finite &= std::isfinite(sum);
      nxt[r] = sum;
    }
    // Checked before the activation: tanh or a sigmoid would hide an overflow behind a saturated, finite value.
    if (!finite)
      return makeError(ErrorCode::kInvalidArgument, "Mlp::predict: layer " + std::to_string(&layer - layers_.data()) +
                                                        " overflows (non-finite values; the model's weights or the inputs are too large)");
    for (std::size_t r = 0; r < layer.outputs; ++r) {
      switch (layer.activation) {
        case MlpActivation::kIdentity:
          break;
        case MlpActivation::kRelu:
          nxt[r] = std::max(nxt[r], 0.0);
          break;
        case MlpActivation::kTanh:
          nxt[r] = std::tanh(nxt[r]);
          break;
        case MlpActivation::kSigmoid:
          nxt[r] = 1.0 / (1.0 + std::exp(-nxt[r]));
          break;
      }
    }
    std::swap(cur, nxt);
    width = layer.outputs;
  }
  for (std::size_t i = 0; i < width; ++i) {
    const double y = hasOutputDestandardiser() ? cur[i] * outStd_[i] + outMean_[i] : cur[i];
    if (!std::isfinite(y)) return makeError(ErrorCode::kInvalidArgument, "Mlp::predict: the output is not finite");
    out[i] = static_cast<Out>(y);
  }
  return Status::success();
}

inline Status Mlp::predict(std::span<const double> in, std::span<double> out, Workspace& ws) const { return run(in, out, ws); }

inline Status Mlp::predict(std::span<const float> in, std::span<float> out, Workspace& ws) const { return run(in, out, ws); }

}  // namespace eemc
