#pragma once
// nn.Conv1d, nn.Conv2d and nn.ConvTranspose2d with PyTorch's parameter shapes and default
// initialisation: conv weight (out, in/groups, k...), transposed weight (in, out/groups, kh, kw).
#include "core/ops.h"
#include "nn/module.h"

namespace rag6d::nn {

struct ConvOptions {
  int64_t in_channels = 0, out_channels = 0;
  int kernel = 1, stride = 1, padding = 0, dilation = 1, groups = 1;
  bool bias = true;
  int output_padding = 0;  // ConvTranspose2d only

  static ConvOptions of(int64_t in, int64_t out, int kernel, int stride = 1, int padding = 0, int groups = 1,
                        bool bias = true) {
    ConvOptions o;
    o.in_channels = in;
    o.out_channels = out;
    o.kernel = kernel;
    o.stride = stride;
    o.padding = padding;
    o.groups = groups;
    o.bias = bias;
    return o;
  }
};

// Conv1d and Conv2d: weight (out, in/groups, k...), optional bias (out).
class Convolution : public Layer {
 public:
  // Makes the output y * scale + shift per output channel (a folded batch norm); adds a bias when
  // there is none.
  void absorb_output_affine(const Tensor& scale, const Tensor& shift);

  ConvOptions options;
  Tensor weight, bias;

 protected:
  Convolution(const ConvOptions& options, const Shape& weight_shape, const char* layer);
};

class Conv1d : public Convolution {
 public:
  explicit Conv1d(const ConvOptions& options);
  Tensor forward(const Tensor& x) override;  // (N, C, L)
};

class Conv2d : public Convolution {
 public:
  explicit Conv2d(const ConvOptions& options);
  Tensor forward(const Tensor& x) override;  // (N, C, H, W)
};

class ConvTranspose2d : public Layer {
 public:
  explicit ConvTranspose2d(const ConvOptions& options);
  Tensor forward(const Tensor& x) override;

  ConvOptions options;
  Tensor weight, bias;
};

}  // namespace rag6d::nn
