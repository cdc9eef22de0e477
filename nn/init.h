#pragma once
// Parameter initialisers with PyTorch's definitions (torch.nn.init), so a freshly built layer has
// the same distribution as its PyTorch counterpart. Fans follow PyTorch: for a weight of shape
// (d0, d1, k...) fan_in = d1 * prod(k) and fan_out = d0 * prod(k).
#include "core/random.h"
#include "core/tensor.h"

namespace rag6d::nn::init {

int64_t fan_in(const Tensor& weight);
int64_t fan_out(const Tensor& weight);

// U(-b, b) with b = gain * sqrt(3 / fan_in), gain = sqrt(2 / (1 + a^2)) (leaky-relu gain).
Tensor& kaiming_uniform_(Tensor& weight, double a, Generator& gen);
// N(0, gain^2 / fan_out), gain sqrt(2): torchvision's ResNet convolutions.
Tensor& kaiming_normal_fan_out_relu_(Tensor& weight, Generator& gen);
Tensor& xavier_uniform_(Tensor& weight, Generator& gen);
// N(0, std^2) resampled into [lo, hi] (absolute bounds, as torch.nn.init.trunc_normal_).
Tensor& trunc_normal_(Tensor& t, double std, Generator& gen, double lo = -2, double hi = 2);

// The default of nn.Linear / nn.ConvNd: kaiming_uniform(a = sqrt(5)) weight and
// U(-1/sqrt(fan_in), 1/sqrt(fan_in)) bias (bias may be undefined).
void linear_default_(Tensor& weight, Tensor& bias, Generator& gen);

}  // namespace rag6d::nn::init
