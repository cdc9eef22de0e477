#include "nn/siren.h"

#include <cmath>
#include <stdexcept>

#include "core/ops.h"
#include "core/random.h"

namespace rag6d::nn {

namespace {
// Sitzmann's bound for every layer after the first.
double later_layer_bound(int64_t in_features, double omega_0) {
  return std::sqrt(6.0 / static_cast<double>(in_features)) / omega_0;
}
}  // namespace

SineLayer::SineLayer(int64_t in_features, int64_t out_features, bool is_first, double omega)
    : omega_0(omega), linear(std::make_shared<Linear>(in_features, out_features)) {
  register_module("linear", linear);
  const double bound = is_first ? 1.0 / static_cast<double>(in_features) : later_layer_bound(in_features, omega_0);
  uniform_(linear->weight, -bound, bound, default_generator());
}

Tensor SineLayer::forward(const Tensor& x) { return sin(mul(linear->forward(x), omega_0)); }

Siren::Siren(const SirenOptions& o) : options(o), net(std::make_shared<Sequential>()) {
  if (o.in_features <= 0 || o.hidden_features <= 0 || o.out_features <= 0 || o.hidden_layers < 1)
    throw std::invalid_argument("Siren: sizes must be positive and hidden_layers >= 1");
  register_module("net", net);
  net->push_back(std::make_shared<SineLayer>(o.in_features, o.hidden_features, true, o.omega_0));
  for (int i = 1; i < o.hidden_layers; ++i)
    net->push_back(std::make_shared<SineLayer>(o.hidden_features, o.hidden_features, false, o.omega_0));
  auto last = std::make_shared<Linear>(o.hidden_features, o.out_features);
  const double bound = later_layer_bound(o.hidden_features, o.omega_0);
  uniform_(last->weight, -bound, bound, default_generator());
  net->push_back(last);
}

}  // namespace rag6d::nn
