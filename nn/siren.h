#pragma once
// Siren (Sitzmann et al. 2020): sine layers y = sin(omega_0 (W x + b)) and a final linear layer.
// Initialisation as the paper: the first layer's weight U(-1/in, 1/in), later layers' (and the
// final linear's) U(-sqrt(6/in)/omega_0, +sqrt(6/in)/omega_0); biases keep nn.Linear's default.
// Names follow the reference code: net.<i>.linear.{weight,bias} for sine layers, net.<last>.*.
#include <memory>

#include "nn/containers.h"
#include "nn/linear.h"

namespace rag6d::nn {

class SineLayer : public Layer {
 public:
  SineLayer(int64_t in_features, int64_t out_features, bool is_first, double omega_0);
  Tensor forward(const Tensor& x) override;

  double omega_0;
  std::shared_ptr<Linear> linear;
};

struct SirenOptions {
  int64_t in_features = 0, hidden_features = 0, out_features = 0;
  int hidden_layers = 1;  // sine layers in total (the first included)
  double omega_0 = 30.0;
};

class Siren : public Layer {
 public:
  explicit Siren(const SirenOptions& options);
  Tensor forward(const Tensor& x) override { return net->forward(x); }

  SirenOptions options;
  std::shared_ptr<Sequential> net;
};

}  // namespace rag6d::nn
