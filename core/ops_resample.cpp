// interpolate_bilinear, interpolate_bicubic and grid_sample: argument checks and autograd nodes
// over core/kernels_resample. Both interpolations run the same separable kernel with per-axis
// tap tables; grid_sample differentiates with respect to the input and the grid.
#include <stdexcept>
#include <string>

#include "core/autograd.h"
#include "core/elementwise_map.h"
#include "core/kernel_input.h"
#include "core/kernels_resample.h"
#include "core/ops.h"

namespace rag6d {

namespace {

using Grads = std::vector<Tensor>;

void check_resize(const char* op, const Tensor& x, int out_h, int out_w) {
  if (x.dim() != 4 || x.size(2) < 1 || x.size(3) < 1)
    throw std::invalid_argument(std::string(op) + ": expected a non-empty input (N, C, H, W), got " +
                                shape_str(x.shape()));
  if (out_h < 1 || out_w < 1)
    throw std::invalid_argument(std::string(op) + ": output size " + std::to_string(out_h) + " x " +
                                std::to_string(out_w) + " for input " + shape_str(x.shape()) + " must be positive");
}

Tensor separable_resample(const char* op, const Tensor& x, const ResampleAxis& rows, const ResampleAxis& cols) {
  const Tensor xc = contiguous_for_kernel(x);
  const int64_t planes = x.size(0) * x.size(1), H = x.size(2), W = x.size(3);
  Tensor out = Tensor::empty({x.size(0), x.size(1), rows.size(), cols.size()}, x.dtype());
  dispatch(x.dtype(), [&](auto zero) {
    using T = decltype(zero);
    resample_forward<T>(planes, H, W, rows, cols, xc.data<T>(), out.data<T>());
  });
  if (!needs_grad({&x})) return out;
  const Shape in_shape = x.shape();
  return record(op, out, {x}, [=](const Tensor& grad) {
    const Tensor gy = contiguous_for_kernel(grad);
    Tensor dx = Tensor::empty(in_shape, gy.dtype());
    dispatch(gy.dtype(), [&](auto zero) {
      using T = decltype(zero);
      resample_backward<T>(planes, H, W, rows, cols, gy.data<T>(), dx.data<T>());
    });
    return Grads{dx};
  });
}

}  // namespace

Tensor interpolate_bilinear(const Tensor& x, int out_h, int out_w, bool align_corners, double scale_h, double scale_w) {
  check_resize("interpolate_bilinear", x, out_h, out_w);
  return separable_resample("interpolate_bilinear", x, bilinear_axis(x.size(2), out_h, align_corners, scale_h),
                            bilinear_axis(x.size(3), out_w, align_corners, scale_w));
}

Tensor interpolate_bicubic(const Tensor& x, int out_h, int out_w, bool align_corners, double scale_h, double scale_w) {
  check_resize("interpolate_bicubic", x, out_h, out_w);
  return separable_resample("interpolate_bicubic", x, bicubic_axis(x.size(2), out_h, align_corners, scale_h),
                            bicubic_axis(x.size(3), out_w, align_corners, scale_w));
}

Tensor grid_sample(const Tensor& x, const Tensor& grid, bool align_corners) {
  if (x.dim() != 4 || grid.dim() != 4 || grid.size(3) != 2 || grid.size(0) != x.size(0) || x.size(2) < 1 ||
      x.size(3) < 1)
    throw std::invalid_argument("grid_sample: expected input (N, C, H, W) and grid (N, Ho, Wo, 2), got " +
                                shape_str(x.shape()) + " and " + shape_str(grid.shape()));
  require_same_dtype(x, grid, "grid_sample");
  GridSampleGeometry g;
  g.batch = x.size(0);
  g.channels = x.size(1);
  g.height = x.size(2);
  g.width = x.size(3);
  g.out_height = grid.size(1);
  g.out_width = grid.size(2);
  g.align_corners = align_corners;
  const Tensor xc = contiguous_for_kernel(x), gc = contiguous_for_kernel(grid);
  Tensor out = Tensor::empty({g.batch, g.channels, g.out_height, g.out_width}, x.dtype());
  dispatch(x.dtype(), [&](auto zero) {
    using T = decltype(zero);
    grid_sample_forward<T>(g, xc.data<T>(), gc.data<T>(), out.data<T>());
  });
  if (!needs_grad({&x, &grid})) return out;
  const bool want_x = x.requires_grad(), want_grid = grid.requires_grad();
  const SavedTensor sx(want_grid ? xc : Tensor()), sg(gc);
  const Shape x_shape = x.shape(), grid_shape = grid.shape();
  return record("grid_sample", out, {x, grid}, [=](const Tensor& grad) {
    const Tensor gy = contiguous_for_kernel(grad);
    Tensor dx = want_x ? Tensor::empty(x_shape, gy.dtype()) : Tensor();
    Tensor dgrid = want_grid ? Tensor::empty(grid_shape, gy.dtype()) : Tensor();
    dispatch(gy.dtype(), [&](auto zero) {
      using T = decltype(zero);
      const Tensor& xs = sx.get("grid_sample");
      grid_sample_backward<T>(g, gy.data<T>(), want_grid ? xs.data<T>() : nullptr, sg.get("grid_sample").data<T>(),
                              want_x ? dx.data<T>() : nullptr, want_grid ? dgrid.data<T>() : nullptr);
    });
    return Grads{dx, dgrid};
  });
}

}  // namespace rag6d
