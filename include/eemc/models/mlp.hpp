#pragma once
// Mlp: a dense feed-forward network (our JSON format "eemc-mlp", docs/model-format.md) evaluated in
// double precision. The loaded model is immutable; evaluation writes only into a caller-owned Workspace,
// so predict() never allocates and one model serves many threads (one Workspace each). The networks are
// small (tens of units), so plain loops serve, and code that runs them does not compile a linear
// algebra library. Loading: <eemc/io/mlp_json.hpp> (JSON), <eemc/io/model_pack.hpp> (binary pack).
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <eemc/core/result.hpp>

namespace eemc {

enum class MlpActivation { kIdentity, kRelu, kTanh, kSigmoid };

// "identity" and "linear" name the same thing; "logistic" (scikit-learn's word) is "sigmoid".
const char* toString(MlpActivation a);

class Mlp {
 public:
  struct Layer {
    std::size_t inputs = 0, outputs = 0;
    std::vector<double> weights;  // outputs x inputs, row-major
    std::vector<double> bias;     // outputs
    MlpActivation activation = MlpActivation::kIdentity;
  };

  // Scratch for one evaluation at a time: two ping-pong buffers as wide as the widest layer.
  class Workspace {
   public:
    Workspace() = default;
    std::size_t capacity() const noexcept { return a_.size(); }

   private:
    friend class Mlp;
    explicit Workspace(std::size_t width) : a_(width), b_(width) {}
    std::vector<double> a_, b_;
  };

  Mlp() = default;

  std::size_t inputSize() const noexcept { return inputSize_; }
  std::size_t outputSize() const noexcept { return layers_.empty() ? inputSize_ : layers_.back().outputs; }
  const std::vector<Layer>& layers() const noexcept { return layers_; }
  bool hasInputStandardiser() const noexcept { return !inMean_.empty(); }
  bool hasOutputDestandardiser() const noexcept { return !outMean_.empty(); }

  Workspace makeWorkspace() const { return Workspace(maxWidth_); }

  // in: inputSize() values, out: outputSize() values. Fails (kInvalidArgument) on a size mismatch or a
  // workspace made for another model; never allocates on success.
  Status predict(std::span<const double> in, std::span<double> out, Workspace& ws) const;
  Status predict(std::span<const float> in, std::span<float> out, Workspace& ws) const;

 private:
  friend struct MlpBuilder;
  friend struct ModelPackCodec;
  template <class In, class Out>
  Status run(std::span<const In> in, std::span<Out> out, Workspace& ws) const;

  std::vector<Layer> layers_;
  std::size_t inputSize_ = 0;
  std::size_t maxWidth_ = 0;
  std::vector<double> inMean_, inStd_, outMean_, outStd_;
};

}  // namespace eemc

#include <eemc/models/impl/mlp_impl.hpp>
