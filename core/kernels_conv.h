#pragma once
// Internal: convolution kernels (im2col + GEMM) as forward/backward pairs over contiguous NCHW data.
// A geometry always describes the forward convolution: an "image" (N, C, H, W) is reduced by a
// weight (O, C/groups, KH, KW) to an output (N, O, OH, OW). conv_transpose2d is the adjoint of that
// map, so it runs the same kernels the other way round (its forward is conv2d_backward_input).
#include <cstdint>

namespace rag6d {

struct ConvGeometry {
  int64_t batch = 1, channels = 1, height = 1, width = 1;   // the image side
  int64_t out_channels = 1, out_height = 1, out_width = 1;  // the reduced side
  int64_t kernel_h = 1, kernel_w = 1, stride_h = 1, stride_w = 1, pad_h = 0, pad_w = 0;
  int64_t dilation_h = 1, dilation_w = 1, groups = 1;

  int64_t group_channels() const { return channels / groups; }
  int64_t group_out_channels() const { return out_channels / groups; }
  int64_t patch_size() const { return group_channels() * kernel_h * kernel_w; }  // rows of im2col
  int64_t image_size() const { return height * width; }
  int64_t out_size() const { return out_height * out_width; }  // columns of im2col
  // A 1x1, stride-1, unpadded convolution is a plain GEMM over the image itself.
  bool pointwise() const {
    return kernel_h == 1 && kernel_w == 1 && stride_h == 1 && stride_w == 1 && pad_h == 0 && pad_w == 0;
  }
};

// Output size of a convolution along one axis (may be <= 0 for invalid arguments).
inline int64_t conv_out_size(int64_t in, int64_t kernel, int64_t stride, int64_t pad, int64_t dilation) {
  const int64_t span = in + 2 * pad - dilation * (kernel - 1) - 1;
  return span < 0 ? 0 : span / stride + 1;
}

// out = conv(image, weight) + bias (bias may be null).
template <class T>
void conv2d_forward(const ConvGeometry& g, const T* image, const T* weight, const T* bias, T* out);
// grad_image = conv^T(grad_out, weight) (assigned, not accumulated).
template <class T>
void conv2d_backward_input(const ConvGeometry& g, const T* grad_out, const T* weight, T* grad_image);
// grad_weight = sum over the batch of grad_out x im2col(image)^T (assigned).
template <class T>
void conv2d_backward_weight(const ConvGeometry& g, const T* image, const T* grad_out, T* grad_weight);

// x (N, C, S) += bias (C), and its adjoint grad_bias (C) = sum of grad (N, C, S) over N and S.
template <class T>
void add_channel_bias(int64_t batch, int64_t channels, int64_t spatial, const T* bias, T* x);
template <class T>
void channel_bias_backward(int64_t batch, int64_t channels, int64_t spatial, const T* grad, T* grad_bias);

}  // namespace rag6d
