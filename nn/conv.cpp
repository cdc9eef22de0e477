#include "nn/conv.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "core/autograd.h"
#include "core/random.h"
#include "nn/init.h"

namespace rag6d::nn {

namespace {
void check(const ConvOptions& o, const char* layer) {
  if (o.in_channels <= 0 || o.out_channels <= 0 || o.kernel <= 0 || o.groups <= 0 || o.in_channels % o.groups ||
      o.out_channels % o.groups)
    throw std::invalid_argument(std::string(layer) + ": channels " + std::to_string(o.in_channels) + " -> " +
                                std::to_string(o.out_channels) + " with kernel " + std::to_string(o.kernel) +
                                " and groups " + std::to_string(o.groups) +
                                " (channels must be positive multiples of groups)");
}

// The weight and optional bias of a convolution, initialised as PyTorch's default.
void make_parameters(const Shape& weight_shape, const ConvOptions& o, Tensor& weight, Tensor& bias) {
  weight = Tensor::empty(weight_shape);
  if (o.bias) bias = Tensor::empty({o.out_channels});
  init::linear_default_(weight, bias, default_generator());
}

}  // namespace

Convolution::Convolution(const ConvOptions& o, const Shape& weight_shape, const char* layer) : options(o) {
  check(o, layer);
  make_parameters(weight_shape, o, weight, bias);
  register_parameter("weight", &weight);
  register_parameter("bias", &bias);
}

void Convolution::absorb_output_affine(const Tensor& scale, const Tensor& shift) {
  const int64_t out = options.out_channels;
  if (scale.shape() != Shape{out} || shift.shape() != Shape{out})
    throw std::invalid_argument("absorb_output_affine: scale " + shape_str(scale.shape()) + " and shift " +
                                shape_str(shift.shape()) + " must both be (" + std::to_string(out) + ")");
  NoGradGuard no_grad;
  Shape per_channel(weight.dim(), 1);
  per_channel[0] = out;
  weight.copy_(mul(weight, scale.to(weight.dtype()).reshape(per_channel)));
  if (!bias.defined()) {
    bias = zeros({out}, weight.dtype());
    register_parameter("bias", &bias);
    options.bias = true;
  }
  bias.copy_(add(mul(bias, scale.to(bias.dtype())), shift.to(bias.dtype())));
}

Conv1d::Conv1d(const ConvOptions& o)
    : Convolution(o, {o.out_channels, o.in_channels / std::max(o.groups, 1), o.kernel}, "Conv1d") {}

Tensor Conv1d::forward(const Tensor& x) {
  return conv1d(x, weight, bias, options.stride, options.padding, options.dilation, options.groups);
}

Conv2d::Conv2d(const ConvOptions& o)
    : Convolution(o, {o.out_channels, o.in_channels / std::max(o.groups, 1), o.kernel, o.kernel}, "Conv2d") {}

Tensor Conv2d::forward(const Tensor& x) {
  return conv2d(x, weight, bias,
                Conv2dOptions::square(options.stride, options.padding, options.dilation, options.groups));
}

ConvTranspose2d::ConvTranspose2d(const ConvOptions& o) : options(o) {
  check(o, "ConvTranspose2d");
  if (o.output_padding >= o.stride && o.output_padding >= o.dilation)
    throw std::invalid_argument("ConvTranspose2d: output_padding " + std::to_string(o.output_padding) +
                                " must be smaller than stride or dilation");
  make_parameters({o.in_channels, o.out_channels / o.groups, o.kernel, o.kernel}, o, weight, bias);
  register_parameter("weight", &weight);
  register_parameter("bias", &bias);
}

Tensor ConvTranspose2d::forward(const Tensor& x) {
  return conv_transpose2d(x, weight, bias, options.stride, options.padding, options.output_padding, options.dilation,
                          options.groups);
}

}  // namespace rag6d::nn
