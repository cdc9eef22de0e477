// conv2d, conv1d and conv_transpose2d: argument checks and autograd nodes over the im2col + GEMM
// kernels of core/kernels_conv. conv1d is conv2d over a height-1 image; conv_transpose2d is the
// adjoint of conv2d, so its forward is conv2d's input gradient and vice versa.
#include <stdexcept>
#include <string>

#include "core/autograd.h"
#include "core/elementwise_map.h"
#include "core/kernel_input.h"
#include "core/kernels_conv.h"
#include "core/ops.h"

namespace rag6d {

namespace {

using Grads = std::vector<Tensor>;

[[noreturn]] void fail(const char* op, const std::string& what) {
  throw std::invalid_argument(std::string(op) + ": " + what);
}

// Per spatial dimension (1 or 2 of them) convolution parameters, as given by the caller.
struct ConvParams {
  std::vector<int64_t> stride, pad, dilation;
  int64_t groups = 1;
};

void check_params(const char* op, const ConvParams& p) {
  bool ok = p.groups >= 1;
  for (size_t d = 0; d < p.stride.size(); ++d) ok = ok && p.stride[d] >= 1 && p.pad[d] >= 0 && p.dilation[d] >= 1;
  if (!ok)
    fail(op, "stride, dilation and groups must be >= 1 and padding >= 0, got stride " + shape_str(p.stride) +
                 ", padding " + shape_str(p.pad) + ", dilation " + shape_str(p.dilation) + ", groups " +
                 std::to_string(p.groups));
}

void check_bias(const char* op, const Tensor& bias, int64_t channels, const Tensor& weight) {
  if (!bias.defined()) return;
  require_same_dtype(bias, weight, op);
  if (bias.dim() != 1 || bias.size(0) != channels)
    fail(op, "bias " + shape_str(bias.shape()) + " does not match the " + std::to_string(channels) +
                 " output channels of weight " + shape_str(weight.shape()));
}

// Checks x (N, C, *spatial) against weight (O, C/groups, *kernel) and returns the output's shape.
Shape check_conv(const char* op, const Tensor& x, const Tensor& weight, const Tensor& bias, const ConvParams& p) {
  const int64_t spatial = static_cast<int64_t>(p.stride.size());
  const char* layout = spatial == 1 ? "input (N, C, L) and weight (O, C/groups, K)"
                                    : "input (N, C, H, W) and weight (O, C/groups, KH, KW)";
  if (x.dim() != spatial + 2 || weight.dim() != spatial + 2)
    fail(op, std::string("expected ") + layout + ", got " + shape_str(x.shape()) + " and " + shape_str(weight.shape()));
  require_same_dtype(x, weight, op);
  check_params(op, p);
  const int64_t channels = x.size(1), out_channels = weight.size(0);
  if (out_channels % p.groups != 0 || channels % p.groups != 0)
    fail(op, "groups " + std::to_string(p.groups) + " must divide the input channels of " + shape_str(x.shape()) +
                 " and the output channels of weight " + shape_str(weight.shape()));
  if (weight.size(1) * p.groups != channels)
    fail(op, "input " + shape_str(x.shape()) + " has " + std::to_string(channels) + " channels but weight " +
                 shape_str(weight.shape()) + " with groups " + std::to_string(p.groups) + " expects " +
                 std::to_string(weight.size(1) * p.groups));
  check_bias(op, bias, out_channels, weight);
  Shape out = {x.size(0), out_channels};
  for (int64_t d = 0; d < spatial; ++d) {
    const int64_t in = x.size(2 + d), k = weight.size(2 + d);
    const int64_t span = in + 2 * p.pad[d] - p.dilation[d] * (k - 1) - 1;
    if (span < 0 || k < 1)
      fail(op, "input " + shape_str(x.shape()) + " is too small for weight " + shape_str(weight.shape()) +
                   " with padding " + shape_str(p.pad) + " and dilation " + shape_str(p.dilation) +
                   " (the output would be empty)");
    out.push_back(span / p.stride[d] + 1);
  }
  return out;
}

// The kernels' geometry from 4-D image, weight and reduced-side shapes.
ConvGeometry geometry(const Shape& image, const Shape& weight, const Shape& reduced, const Conv2dOptions& o) {
  ConvGeometry g;
  g.batch = image[0];
  g.channels = image[1];
  g.height = image[2];
  g.width = image[3];
  g.out_channels = reduced[1];
  g.out_height = reduced[2];
  g.out_width = reduced[3];
  g.kernel_h = weight[2];
  g.kernel_w = weight[3];
  g.stride_h = o.stride_h;
  g.stride_w = o.stride_w;
  g.pad_h = o.pad_h;
  g.pad_w = o.pad_w;
  g.dilation_h = o.dilation_h;
  g.dilation_w = o.dilation_w;
  g.groups = o.groups;
  return g;
}

// The three maps of the convolution, each into a new tensor: reduce an image (forward), expand a
// reduced-side tensor back to an image (the adjoint), and the weight gradient.
Tensor reduce_image(const ConvGeometry& g, const Tensor& image, const Tensor& weight, const Tensor& bias) {
  Tensor out = Tensor::empty({g.batch, g.out_channels, g.out_height, g.out_width}, image.dtype());
  dispatch(image.dtype(), [&](auto zero) {
    using T = decltype(zero);
    conv2d_forward<T>(g, image.data<T>(), weight.data<T>(), bias.defined() ? bias.data<T>() : nullptr, out.data<T>());
  });
  return out;
}

Tensor expand_to_image(const ConvGeometry& g, const Tensor& reduced, const Tensor& weight) {
  Tensor image = Tensor::empty({g.batch, g.channels, g.height, g.width}, reduced.dtype());
  dispatch(reduced.dtype(), [&](auto zero) {
    using T = decltype(zero);
    conv2d_backward_input<T>(g, reduced.data<T>(), weight.data<T>(), image.data<T>());
  });
  return image;
}

Tensor weight_gradient(const ConvGeometry& g, const Tensor& image, const Tensor& reduced, const Shape& weight_shape) {
  Tensor grad = Tensor::empty(weight_shape, image.dtype());
  dispatch(image.dtype(), [&](auto zero) {
    using T = decltype(zero);
    conv2d_backward_weight<T>(g, image.data<T>(), reduced.data<T>(), grad.data<T>());
  });
  return grad;
}

// Per-channel sum of a contiguous (N, C, H, W) gradient.
Tensor bias_gradient(const Tensor& grad) {
  Tensor out = Tensor::empty({grad.size(1)}, grad.dtype());
  dispatch(grad.dtype(), [&](auto zero) {
    using T = decltype(zero);
    channel_bias_backward<T>(grad.size(0), grad.size(1), grad.size(2) * grad.size(3), grad.data<T>(), out.data<T>());
  });
  return out;
}

// conv2d on checked 4-D operands; out_shape from check_conv.
Tensor conv2d_checked(const Tensor& x, const Tensor& weight, const Tensor& bias, const Conv2dOptions& o,
                      const Shape& out_shape) {
  const Tensor xc = contiguous_for_kernel(x), wc = contiguous_for_kernel(weight), bc = contiguous_for_kernel(bias);
  const ConvGeometry g = geometry(x.shape(), weight.shape(), out_shape, o);
  Tensor out = reduce_image(g, xc, wc, bc);
  if (!needs_grad({&x, &weight, &bias})) return out;
  const bool gx = x.requires_grad(), gw = weight.requires_grad(), gb = bias.defined() && bias.requires_grad();
  // Each gradient needs only the other operand.
  const SavedTensor sx(gw ? xc : Tensor()), sw(gx ? wc : Tensor());
  const Shape weight_shape = weight.shape();
  return record("conv2d", out, {x, weight, bias}, [=](const Tensor& grad) {
    const Tensor gy = contiguous_for_kernel(grad);
    return Grads{gx ? expand_to_image(g, gy, sw.get("conv2d")) : Tensor(),
                 gw ? weight_gradient(g, sx.get("conv2d"), gy, weight_shape) : Tensor(),
                 gb ? bias_gradient(gy) : Tensor()};
  });
}

// Checks x (N, C, H, W) against weight (C, O/groups, KH, KW) and returns the output's shape.
Shape check_conv_transpose(const Tensor& x, const Tensor& weight, const Tensor& bias, int stride, int pad,
                           int output_padding, int dilation, int groups) {
  const char* op = "conv_transpose2d";
  if (x.dim() != 4 || weight.dim() != 4 || weight.size(2) < 1 || weight.size(3) < 1)
    fail(op, "expected input (N, C, H, W) and weight (C, O/groups, KH, KW), got " + shape_str(x.shape()) + " and " +
                 shape_str(weight.shape()));
  require_same_dtype(x, weight, op);
  check_params(op, {{stride}, {pad}, {dilation}, groups});
  if (output_padding < 0 || (output_padding >= stride && output_padding >= dilation))
    fail(op, "output_padding " + std::to_string(output_padding) + " must be >= 0 and smaller than stride " +
                 std::to_string(stride) + " or dilation " + std::to_string(dilation));
  if (x.size(1) != weight.size(0) || weight.size(0) % groups != 0)
    fail(op, "input " + shape_str(x.shape()) + " does not match weight " + shape_str(weight.shape()) +
                 " (C, O/groups, KH, KW) with groups " + std::to_string(groups));
  const int64_t out_channels = weight.size(1) * groups;
  check_bias(op, bias, out_channels, weight);
  Shape out = {x.size(0), out_channels, 0, 0};
  for (int d = 0; d < 2; ++d) {
    out[2 + d] = (x.size(2 + d) - 1) * stride - 2 * pad + dilation * (weight.size(2 + d) - 1) + output_padding + 1;
    if (out[2 + d] <= 0)
      fail(op, "input " + shape_str(x.shape()) + " with weight " + shape_str(weight.shape()) + ", stride " +
                   std::to_string(stride) + " and padding " + std::to_string(pad) + " gives an empty output");
  }
  return out;
}

}  // namespace

Tensor conv2d(const Tensor& x, const Tensor& weight, const Tensor& bias, const Conv2dOptions& o) {
  const ConvParams p{{o.stride_h, o.stride_w}, {o.pad_h, o.pad_w}, {o.dilation_h, o.dilation_w}, o.groups};
  const Shape out_shape = check_conv("conv2d", x, weight, bias, p);
  return conv2d_checked(x, weight, bias, o, out_shape);
}

Tensor conv1d(const Tensor& x, const Tensor& weight, const Tensor& bias, int stride, int pad, int dilation,
              int groups) {
  const Shape out_shape = check_conv("conv1d", x, weight, bias, {{stride}, {pad}, {dilation}, groups});
  // A length-L sequence is a 1 x L image (k = 1 becomes the pointwise GEMM).
  const Conv2dOptions o{1, stride, 0, pad, 1, dilation, groups};
  const Shape out4 = {out_shape[0], out_shape[1], 1, out_shape[2]};
  return conv2d_checked(x.unsqueeze(2), weight.unsqueeze(2), bias, o, out4).squeeze(2);
}

Tensor conv_transpose2d(const Tensor& x, const Tensor& weight, const Tensor& bias, int stride, int pad,
                        int output_padding, int dilation, int groups) {
  const char* op = "conv_transpose2d";
  const Shape image = check_conv_transpose(x, weight, bias, stride, pad, output_padding, dilation, groups);
  // The convolution this op is the adjoint of maps the output (image) back to x's shape.
  const ConvGeometry g =
      geometry(image, weight.shape(), x.shape(), Conv2dOptions::square(stride, pad, dilation, groups));
  const Tensor xc = contiguous_for_kernel(x), wc = contiguous_for_kernel(weight), bc = contiguous_for_kernel(bias);
  Tensor out = expand_to_image(g, xc, wc);
  if (bc.defined())
    dispatch(out.dtype(), [&](auto zero) {
      using T = decltype(zero);
      add_channel_bias<T>(g.batch, g.channels, g.image_size(), bc.data<T>(), out.data<T>());
    });
  if (!needs_grad({&x, &weight, &bias})) return out;
  const bool gx = x.requires_grad(), gw = weight.requires_grad(), gb = bias.defined() && bias.requires_grad();
  const SavedTensor sx(gw ? xc : Tensor()), sw(gx ? wc : Tensor());
  const Shape weight_shape = weight.shape();
  return record(op, out, {x, weight, bias}, [=](const Tensor& grad) {
    const Tensor gy = contiguous_for_kernel(grad);
    return Grads{gx ? reduce_image(g, gy, sw.get(op), Tensor()) : Tensor(),
                 gw ? weight_gradient(g, gy, sx.get(op), weight_shape) : Tensor(), gb ? bias_gradient(gy) : Tensor()};
  });
}

}  // namespace rag6d
