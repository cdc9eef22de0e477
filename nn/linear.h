#pragma once
// nn.Linear: y = x W^T + b, weight (out, in). PyTorch's default initialisation.
#include "nn/module.h"

namespace rag6d::nn {

class Linear : public Layer {
 public:
  Linear(int64_t in_features, int64_t out_features, bool bias = true);
  Tensor forward(const Tensor& x) override;

  Tensor weight, bias;  // bias undefined when disabled
};

}  // namespace rag6d::nn
