#include "nn/pos_embed.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/ops.h"

namespace rag6d::nn {

namespace {
// Keys' cubic convolution kernel with parameter a (PyTorch's cubic_convolution1/2).
double cubic(double x, double a) {
  x = std::abs(x);
  if (x < 1) return ((a + 2) * x - (a + 3)) * x * x + 1;
  if (x < 2) return ((a * x - 5 * a) * x + 8 * a) * x - 4 * a;
  return 0;
}

// Input pixels per output pixel, as PyTorch's area_pixel_compute_scale (align_corners = false).
double source_scale(int64_t in, int64_t out, double offset) {
  return offset > 0 ? static_cast<double>(in) / (static_cast<double>(out) + offset)
                    : static_cast<double>(in) / static_cast<double>(out);
}

void plain_row(std::vector<double>& row, int64_t in, int64_t i, double scale) {
  const double src = scale * (i + 0.5) - 0.5;
  const double left = std::floor(src), t = src - left;
  for (int k = -1; k <= 2; ++k) {
    const int64_t j = std::clamp<int64_t>(static_cast<int64_t>(left) + k, 0, in - 1);
    row[j] += cubic(t - k, -0.75);
  }
}

void antialiased_row(std::vector<double>& row, int64_t in, int64_t i, double scale) {
  const double support = scale >= 1 ? 2.0 * scale : 2.0;
  const double inv_scale = scale >= 1 ? 1.0 / scale : 1.0;
  const double center = scale * (i + 0.5);
  const int64_t lo = std::max<int64_t>(static_cast<int64_t>(center - support + 0.5), 0);
  const int64_t hi = std::min<int64_t>(static_cast<int64_t>(center + support + 0.5), in);
  double total = 0;
  for (int64_t j = lo; j < hi; ++j) total += row[j] = cubic((j - center + 0.5) * inv_scale, -0.5);
  if (total != 0)
    for (int64_t j = lo; j < hi; ++j) row[j] /= total;
}
}  // namespace

Tensor bicubic_resize_matrix(int64_t in, int64_t out, double offset, bool antialias, DType dtype) {
  if (in <= 0 || out <= 0) throw std::invalid_argument("bicubic_resize_matrix: sizes must be positive");
  const double scale = source_scale(in, out, offset);
  std::vector<double> values(out * in, 0.0);
  for (int64_t i = 0; i < out; ++i) {
    std::vector<double> row(in, 0.0);
    if (antialias)
      antialiased_row(row, in, i, scale);
    else
      plain_row(row, in, i, scale);
    std::copy(row.begin(), row.end(), values.begin() + i * in);
  }
  return from_vector(values, {out, in}, dtype);
}

Tensor resize_pos_embed_grid(const Tensor& grid, int64_t out_h, int64_t out_w, double offset, bool antialias) {
  if (grid.dim() != 3 || grid.size(0) != grid.size(1))
    throw std::invalid_argument("resize_pos_embed_grid: expected a square grid (M, M, D), got " +
                                shape_str(grid.shape()));
  const int64_t M = grid.size(0), D = grid.size(2);
  const Tensor rows = bicubic_resize_matrix(M, out_h, offset, antialias, grid.dtype());
  const Tensor cols = bicubic_resize_matrix(M, out_w, offset, antialias, grid.dtype());
  Tensor t = matmul(rows, grid.reshape({M, M * D})).reshape({out_h, M, D});  // resample rows
  t = matmul(cols, t.permute({1, 0, 2}).reshape({M, out_h * D}));            // then columns
  return t.reshape({out_w, out_h, D}).permute({1, 0, 2});
}

}  // namespace rag6d::nn
