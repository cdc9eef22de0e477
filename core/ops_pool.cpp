// max_pool2d, avg_pool2d and adaptive_avg_pool2d: argument checks and autograd nodes over the
// window kernels of core/kernels_pool. max_pool2d saves the argmax of every window for backward.
#include <memory>
#include <stdexcept>
#include <string>

#include "core/autograd.h"
#include "core/kernel_input.h"
#include "core/kernels_pool.h"
#include "core/ops.h"
#include "core/strided.h"

namespace rag6d {

namespace {

using Grads = std::vector<Tensor>;

void check_image(const char* op, const Tensor& x) {
  if (x.dim() != 4)
    throw std::invalid_argument(std::string(op) + ": expected input (N, C, H, W), got " + shape_str(x.shape()));
}

// Checks a sliding pooling and returns its geometry (the output is floor-sized, as ceil_mode = false).
PoolGeometry sliding_geometry(const char* op, const Tensor& x, int kernel, int stride, int pad) {
  check_image(op, x);
  const std::string args = " (kernel " + std::to_string(kernel) + ", stride " + std::to_string(stride) + ", padding " +
                           std::to_string(pad) + ")";
  if (kernel < 1 || stride < 1 || pad < 0 || pad > kernel / 2)
    throw std::invalid_argument(std::string(op) + ": kernel and stride must be >= 1 and padding in [0, kernel / 2]" +
                                args);
  const int64_t H = x.size(2), W = x.size(3);
  const int64_t out_h = (H + 2 * pad - kernel) / stride + 1, out_w = (W + 2 * pad - kernel) / stride + 1;
  if (H + 2 * pad < kernel || W + 2 * pad < kernel)
    throw std::invalid_argument(std::string(op) + ": input " + shape_str(x.shape()) + " is smaller than the window" +
                                args);
  return {x.size(0) * x.size(1), H, W, sliding_pool_axis(H, out_h, kernel, stride, pad),
          sliding_pool_axis(W, out_w, kernel, stride, pad)};
}

Shape output_shape(const Tensor& x, const PoolGeometry& g) {
  return {x.size(0), x.size(1), g.rows.size(), g.cols.size()};
}

// Average pooling over the windows of g, with its adjoint as the backward.
Tensor average_pool(const char* op, const Tensor& x, const PoolGeometry& g) {
  const Tensor xc = contiguous_for_kernel(x);
  Tensor out = Tensor::empty(output_shape(x, g), x.dtype());
  dispatch(x.dtype(), [&](auto zero) {
    using T = decltype(zero);
    avg_pool2d_forward<T>(g, xc.data<T>(), out.data<T>());
  });
  const Shape in_shape = x.shape();
  return record(op, out, {x}, [g, in_shape](const Tensor& grad) {
    const Tensor gy = contiguous_for_kernel(grad);
    Tensor dx = Tensor::empty(in_shape, gy.dtype());
    dispatch(gy.dtype(), [&](auto zero) {
      using T = decltype(zero);
      avg_pool2d_backward<T>(g, gy.data<T>(), dx.data<T>());
    });
    return Grads{dx};
  });
}

}  // namespace

Tensor max_pool2d(const Tensor& x, int kernel, int stride, int pad) {
  const PoolGeometry g = sliding_geometry("max_pool2d", x, kernel, stride, pad);
  const Tensor xc = contiguous_for_kernel(x);
  Tensor out = Tensor::empty(output_shape(x, g), x.dtype());
  auto argmax = std::make_shared<std::vector<int32_t>>(out.numel());
  dispatch(x.dtype(), [&](auto zero) {
    using T = decltype(zero);
    max_pool2d_forward<T>(g, xc.data<T>(), out.data<T>(), argmax->data());
  });
  if (!needs_grad({&x})) return out;
  const Shape in_shape = x.shape();
  return record("max_pool2d", out, {x}, [g, in_shape, argmax](const Tensor& grad) {
    const Tensor gy = contiguous_for_kernel(grad);
    Tensor dx = Tensor::empty(in_shape, gy.dtype());
    dispatch(gy.dtype(), [&](auto zero) {
      using T = decltype(zero);
      max_pool2d_backward<T>(g, gy.data<T>(), argmax->data(), dx.data<T>());
    });
    return Grads{dx};
  });
}

Tensor avg_pool2d(const Tensor& x, int kernel, int stride, int pad) {
  return average_pool("avg_pool2d", x, sliding_geometry("avg_pool2d", x, kernel, stride, pad));
}

Tensor adaptive_avg_pool2d(const Tensor& x, int out_h, int out_w) {
  check_image("adaptive_avg_pool2d", x);
  if (out_h < 1 || out_w < 1 || x.size(2) < 1 || x.size(3) < 1)
    throw std::invalid_argument("adaptive_avg_pool2d: output size " + std::to_string(out_h) + " x " +
                                std::to_string(out_w) + " for input " + shape_str(x.shape()) +
                                " (both need positive sizes)");
  const int64_t H = x.size(2), W = x.size(3);
  return average_pool("adaptive_avg_pool2d", x,
                      {x.size(0) * x.size(1), H, W, adaptive_pool_axis(H, out_h), adaptive_pool_axis(W, out_w)});
}

}  // namespace rag6d
