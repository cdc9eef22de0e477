#pragma once
// U-Net decoder pieces: the "double conv" ((Conv3x3 pad 1 + ReLU) x 2, no normalisation) and the
// up step (bilinear x2 with align_corners = true, then concatenation with the skip features).
#include <memory>

#include "nn/containers.h"

namespace rag6d::nn {

class DoubleConv : public Layer {
 public:
  DoubleConv(int64_t in_channels, int64_t mid_channels, int64_t out_channels);
  Tensor forward(const Tensor& x) override { return net->forward(x); }

  std::shared_ptr<Sequential> net;  // net.0 and net.2 are the convolutions
};

// (N, C, H, W) -> (N, C, 2H, 2W), bilinear with align_corners = true.
Tensor upsample2x(const Tensor& x);
// upsample2x(x) concatenated with skip (N, Cs, 2H, 2W) along channels: (N, C + Cs, 2H, 2W).
Tensor upsample2x_concat(const Tensor& x, const Tensor& skip);

}  // namespace rag6d::nn
