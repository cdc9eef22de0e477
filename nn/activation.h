#pragma once
// Parameter-free layers: activations (ReLU, exact-erf GELU) and Dropout, so they can sit
// in a Sequential.
#include "core/ops.h"
#include "core/random.h"
#include "nn/module.h"

namespace rag6d::nn {

class ReLU : public Layer {
 public:
  Tensor forward(const Tensor& x) override { return relu(x); }
};

class GELU : public Layer {
 public:
  Tensor forward(const Tensor& x) override { return gelu(x); }
};

// Inverted dropout in training mode, identity in eval mode.
class Dropout : public Layer {
 public:
  explicit Dropout(double p = 0.5, Generator& gen = default_generator()) : p(p), gen_(gen) {}
  Tensor forward(const Tensor& x) override { return p > 0 ? dropout(x, p, is_training(), gen_) : x; }

  double p;

 private:
  Generator& gen_;
};

}  // namespace rag6d::nn
