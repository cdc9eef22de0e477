#pragma once
// Internal: 2-D pooling kernels as forward/backward pairs over contiguous (planes, H, W) data, one
// plane per (image, channel). Each output averages or maximises a rectangular input window given
// per axis, so sliding and adaptive pooling share one kernel.
#include <cstdint>
#include <vector>

namespace rag6d {

// One axis: output i pools the inputs [start[i], end[i]) and, for averages, divides by divisor[i].
struct PoolAxis {
  std::vector<int64_t> start, end, divisor;
  int64_t size() const { return static_cast<int64_t>(start.size()); }
};

// Windows of `kernel` inputs every `stride`, the image padded by `pad` on both sides and clipped to
// it; the divisor counts the padding (count_include_pad = true).
PoolAxis sliding_pool_axis(int64_t in, int64_t out, int64_t kernel, int64_t stride, int64_t pad);
// PyTorch's adaptive windows: [floor(i * in / out), ceil((i + 1) * in / out)).
PoolAxis adaptive_pool_axis(int64_t in, int64_t out);

struct PoolGeometry {
  int64_t planes = 1, height = 1, width = 1;
  PoolAxis rows, cols;
  int64_t out_size() const { return rows.size() * cols.size(); }
};

// y = window maximum (NaN propagates); argmax = the index within its plane of the input chosen.
template <class T>
void max_pool2d_forward(const PoolGeometry& g, const T* x, T* y, int32_t* argmax);
// dx = 0, then dx[argmax] += dy.
template <class T>
void max_pool2d_backward(const PoolGeometry& g, const T* dy, const int32_t* argmax, T* dx);

// y = window sum / (row divisor * column divisor), and its adjoint (dx assigned).
template <class T>
void avg_pool2d_forward(const PoolGeometry& g, const T* x, T* y);
template <class T>
void avg_pool2d_backward(const PoolGeometry& g, const T* dy, T* dx);

}  // namespace rag6d
