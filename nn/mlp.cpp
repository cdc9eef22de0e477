#include "nn/mlp.h"

#include <stdexcept>

#include "nn/activation.h"
#include "nn/linear.h"

namespace rag6d::nn {

std::shared_ptr<Layer> make_activation(Activation kind) {
  if (kind == Activation::GELU) return std::make_shared<GELU>();
  return std::make_shared<ReLU>();
}

MLP::MLP(const std::vector<int64_t>& widths, Activation activation) : layers(std::make_shared<Sequential>()) {
  if (widths.size() < 2) throw std::invalid_argument("MLP: needs at least an input and an output width");
  register_module("layers", layers);
  for (size_t i = 0; i + 1 < widths.size(); ++i) {
    layers->push_back(std::make_shared<Linear>(widths[i], widths[i + 1]));
    if (i + 2 < widths.size()) layers->push_back(make_activation(activation));
  }
}

}  // namespace rag6d::nn
