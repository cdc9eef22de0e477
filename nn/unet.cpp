#include "nn/unet.h"

#include <stdexcept>

#include "core/ops.h"
#include "nn/activation.h"
#include "nn/conv.h"

namespace rag6d::nn {

DoubleConv::DoubleConv(int64_t in_channels, int64_t mid_channels, int64_t out_channels)
    : net(std::make_shared<Sequential>()) {
  register_module("net", net);
  net->push_back(std::make_shared<Conv2d>(ConvOptions::of(in_channels, mid_channels, 3, 1, 1)));
  net->push_back(std::make_shared<ReLU>());
  net->push_back(std::make_shared<Conv2d>(ConvOptions::of(mid_channels, out_channels, 3, 1, 1)));
  net->push_back(std::make_shared<ReLU>());
}

Tensor upsample2x(const Tensor& x) {
  if (x.dim() != 4) throw std::invalid_argument("upsample2x: expected (N, C, H, W), got " + shape_str(x.shape()));
  return interpolate_bilinear(x, static_cast<int>(2 * x.size(2)), static_cast<int>(2 * x.size(3)), true);
}

Tensor upsample2x_concat(const Tensor& x, const Tensor& skip) {
  const Tensor up = upsample2x(x);
  if (skip.dim() != 4 || skip.size(0) != up.size(0) || skip.size(2) != up.size(2) || skip.size(3) != up.size(3))
    throw std::invalid_argument("upsample2x_concat: skip " + shape_str(skip.shape()) + " does not match upsampled " +
                                shape_str(up.shape()));
  return cat({up, skip}, 1);
}

}  // namespace rag6d::nn
