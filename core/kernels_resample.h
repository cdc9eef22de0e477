#pragma once
// Internal: resampling kernels as forward/backward pairs over contiguous NCHW data.
// Bilinear and bicubic interpolation are separable: each output row (column) reads a few input
// rows (columns) with fixed weights, listed per axis, so one kernel pair serves both.
#include <cstdint>
#include <vector>

namespace rag6d {

// One axis: output i = sum over t < taps of weight[i * taps + t] * input[index[i * taps + t]].
struct ResampleAxis {
  int64_t taps = 1;
  std::vector<int64_t> index;
  std::vector<double> weight;
  int64_t size() const { return static_cast<int64_t>(index.size()) / taps; }
};

// PyTorch's source indices: align_corners maps the corner pixel centres onto each other
// (step (in - 1) / (out - 1)); otherwise pixel areas are aligned (step in / out, or 1 / scale_factor
// when scale_factor > 0, with half-pixel offsets) and, for bilinear only, source positions below 0
// are clamped to 0.
ResampleAxis bilinear_axis(int64_t in, int64_t out, bool align_corners, double scale_factor);
// Keys' cubic convolution with A = -0.75 over the 4 nearest inputs, indices clamped to the border.
ResampleAxis bicubic_axis(int64_t in, int64_t out, bool align_corners, double scale_factor);

// y (planes, OH, OW) from x (planes, H, W); the backward assigns dx.
template <class T>
void resample_forward(int64_t planes, int64_t height, int64_t width, const ResampleAxis& rows, const ResampleAxis& cols,
                      const T* x, T* y);
template <class T>
void resample_backward(int64_t planes, int64_t height, int64_t width, const ResampleAxis& rows,
                       const ResampleAxis& cols, const T* dy, T* dx);

// grid_sample, bilinear with zero padding: x (N, C, H, W), grid (N, OH, OW, 2) with (x, y) in
// [-1, 1], y (N, C, OH, OW).
struct GridSampleGeometry {
  int64_t batch = 1, channels = 1, height = 1, width = 1, out_height = 1, out_width = 1;
  bool align_corners = false;
};

template <class T>
void grid_sample_forward(const GridSampleGeometry& g, const T* x, const T* grid, T* y);
// dx and dgrid are assigned; either may be null when not wanted.
template <class T>
void grid_sample_backward(const GridSampleGeometry& g, const T* dy, const T* x, const T* grid, T* dx, T* dgrid);

}  // namespace rag6d
