#pragma once
// A plain multi-layer perceptron: Linear + activation between consecutive widths, no activation
// after the last Linear. Names layers.<i>.{weight,bias} (activations take indices too, as in an
// nn.Sequential).
#include <memory>
#include <string>
#include <vector>

#include "nn/containers.h"

namespace rag6d::nn {

enum class Activation { ReLU, GELU };

// One activation layer of the given kind.
std::shared_ptr<Layer> make_activation(Activation kind);

class MLP : public Layer {
 public:
  // widths = {in, hidden..., out}, at least two entries.
  explicit MLP(const std::vector<int64_t>& widths, Activation activation = Activation::ReLU);
  Tensor forward(const Tensor& x) override { return layers->forward(x); }

  std::shared_ptr<Sequential> layers;
};

}  // namespace rag6d::nn
