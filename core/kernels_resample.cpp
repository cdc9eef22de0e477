// Resampling kernels: separable interpolation through per-axis tap tables, and bilinear
// grid_sample. Planes (or images) are independent, so every loop is parallel over them.
#include "core/kernels_resample.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"

namespace rag6d {

namespace {

double source_step(int64_t in, int64_t out, bool align_corners, double scale_factor) {
  if (align_corners) return out > 1 ? double(in - 1) / double(out - 1) : 0.0;
  return scale_factor > 0 ? 1.0 / scale_factor : double(in) / double(out);
}

// The input position that output i samples (before bilinear's clamp at 0).
double source_position(double scale, int64_t i, bool align_corners) {
  return align_corners ? scale * double(i) : scale * (double(i) + 0.5) - 0.5;
}

// floor(position), kept <= in - 1, and the fraction past it in [0, 1] (PyTorch's guard).
void split_position(double position, int64_t in, int64_t& index, double& fraction) {
  index = std::min(static_cast<int64_t>(std::floor(position)), in - 1);
  fraction = std::clamp(position - double(index), 0.0, 1.0);
}

constexpr double kCubicA = -0.75;
double cubic_near(double d) { return ((kCubicA + 2) * d - (kCubicA + 3)) * d * d + 1; }                   // |d| <= 1
double cubic_far(double d) { return ((kCubicA * d - 5 * kCubicA) * d + 8 * kCubicA) * d - 4 * kCubicA; }  // 1 < |d| < 2

}  // namespace

ResampleAxis bilinear_axis(int64_t in, int64_t out, bool align_corners, double scale_factor) {
  ResampleAxis a;
  a.taps = 2;
  const double scale = source_step(in, out, align_corners, scale_factor);
  for (int64_t i = 0; i < out; ++i) {
    int64_t i0;
    double t;
    split_position(std::max(source_position(scale, i, align_corners), 0.0), in, i0, t);
    a.index.insert(a.index.end(), {i0, i0 < in - 1 ? i0 + 1 : i0});
    a.weight.insert(a.weight.end(), {1 - t, t});
  }
  return a;
}

ResampleAxis bicubic_axis(int64_t in, int64_t out, bool align_corners, double scale_factor) {
  ResampleAxis a;
  a.taps = 4;
  const double scale = source_step(in, out, align_corners, scale_factor);
  for (int64_t i = 0; i < out; ++i) {
    int64_t i0;
    double t;
    split_position(source_position(scale, i, align_corners), in, i0, t);
    for (int64_t k = -1; k <= 2; ++k) a.index.push_back(std::clamp<int64_t>(i0 + k, 0, in - 1));
    a.weight.insert(a.weight.end(), {cubic_far(t + 1), cubic_near(t), cubic_near(1 - t), cubic_far(2 - t)});
  }
  return a;
}

namespace {

// One row of the column pass, with the tap count known at compile time (2 or 4) so that the
// inner loop unrolls: out[ow] = sum_t weight[ow, t] * row[index[ow, t]], and its adjoint.
template <int64_t Taps, class T>
void gather_columns(const T* row, int64_t count, const int64_t* index, const T* weight, T* out) {
  for (int64_t o = 0; o < count; ++o) {
    T s = 0;
    for (int64_t t = 0; t < Taps; ++t) s += weight[o * Taps + t] * row[index[o * Taps + t]];
    out[o] = s;
  }
}

template <int64_t Taps, class T>
void scatter_columns(const T* in, int64_t count, const int64_t* index, const T* weight, T* row) {
  for (int64_t o = 0; o < count; ++o)
    for (int64_t t = 0; t < Taps; ++t) row[index[o * Taps + t]] += weight[o * Taps + t] * in[o];
}

// The row pass: out row oh = sum_t weight[oh, t] * buffer row index[oh, t] (contiguous rows, so
// it vectorises), and its adjoint.
template <class T>
void combine_rows(const T* buffer, int64_t width, const ResampleAxis& rows, const T* weight, T* out) {
  for (int64_t oh = 0; oh < rows.size(); ++oh) {
    T* o = out + oh * width;
    std::fill_n(o, width, T(0));
    for (int64_t t = 0; t < rows.taps; ++t) {
      const T w = weight[oh * rows.taps + t];
      const T* b = buffer + rows.index[oh * rows.taps + t] * width;
      for (int64_t i = 0; i < width; ++i) o[i] += w * b[i];
    }
  }
}

template <class T>
void spread_rows(const T* in, int64_t width, const ResampleAxis& rows, const T* weight, T* buffer) {
  for (int64_t oh = 0; oh < rows.size(); ++oh)
    for (int64_t t = 0; t < rows.taps; ++t) {
      const T w = weight[oh * rows.taps + t];
      T* b = buffer + rows.index[oh * rows.taps + t] * width;
      for (int64_t i = 0; i < width; ++i) b[i] += w * in[oh * width + i];
    }
}

template <class T>
std::vector<T> weights_as(const ResampleAxis& axis) {
  return std::vector<T>(axis.weight.begin(), axis.weight.end());
}

// Runs f(plane, buffer) for every plane, with one (H, OW) buffer per chunk of planes.
template <class T, class F>
void for_each_plane(int64_t planes, int64_t height, const ResampleAxis& rows, const ResampleAxis& cols, F&& f) {
  const int64_t buffer_size = height * cols.size();
  parallel_for(planes, (height + rows.size()) * cols.size(), [&](int64_t begin, int64_t end) {
    std::vector<T> buffer(buffer_size);
    for (int64_t p = begin; p < end; ++p) f(p, buffer.data());
  });
}

}  // namespace

// Two passes per plane: along each input row into a (H, OW) buffer, then along the columns of
// the buffer into the output. The backward runs the adjoint passes in reverse order.
template <class T>
void resample_forward(int64_t planes, int64_t height, int64_t width, const ResampleAxis& rows, const ResampleAxis& cols,
                      const T* x, T* y) {
  const int64_t OW = cols.size();
  const std::vector<T> wr = weights_as<T>(rows), wc = weights_as<T>(cols);
  const auto gather = cols.taps == 2 ? gather_columns<2, T> : gather_columns<4, T>;
  for_each_plane<T>(planes, height, rows, cols, [&](int64_t p, T* buffer) {
    const T* in = x + p * height * width;
    for (int64_t ih = 0; ih < height; ++ih) gather(in + ih * width, OW, cols.index.data(), wc.data(), buffer + ih * OW);
    combine_rows(buffer, OW, rows, wr.data(), y + p * rows.size() * OW);
  });
}

template <class T>
void resample_backward(int64_t planes, int64_t height, int64_t width, const ResampleAxis& rows,
                       const ResampleAxis& cols, const T* dy, T* dx) {
  const int64_t OW = cols.size();
  const std::vector<T> wr = weights_as<T>(rows), wc = weights_as<T>(cols);
  const auto scatter = cols.taps == 2 ? scatter_columns<2, T> : scatter_columns<4, T>;
  for_each_plane<T>(planes, height, rows, cols, [&](int64_t p, T* buffer) {
    std::fill_n(buffer, height * OW, T(0));
    spread_rows(dy + p * rows.size() * OW, OW, rows, wr.data(), buffer);
    T* grad = dx + p * height * width;
    std::fill_n(grad, height * width, T(0));
    for (int64_t ih = 0; ih < height; ++ih)
      scatter(buffer + ih * OW, OW, cols.index.data(), wc.data(), grad + ih * width);
  });
}

namespace {

// Where one grid entry samples: the top-left neighbour (x0, y0), the fractions past it, and the
// derivative of the pixel position with respect to the normalised coordinate.
template <class T>
struct SamplePoint {
  int64_t x0 = 0, y0 = 0;
  T fx = 0, fy = 0;
  T dpos_x = 0, dpos_y = 0;
  bool valid = false;  // false for NaN coordinates (sampled as zero padding)
};

template <class T>
SamplePoint<T> locate(const GridSampleGeometry& g, T gx, T gy) {
  SamplePoint<T> s;
  const T W = T(g.width), H = T(g.height);
  // align_corners: -1 and 1 are the centres of the corner pixels; otherwise their outer edges.
  T px = g.align_corners ? (gx + 1) / 2 * (W - 1) : ((gx + 1) * W - 1) / 2;
  T py = g.align_corners ? (gy + 1) / 2 * (H - 1) : ((gy + 1) * H - 1) / 2;
  s.dpos_x = g.align_corners ? (W - 1) / 2 : W / 2;
  s.dpos_y = g.align_corners ? (H - 1) / 2 : H / 2;
  if (std::isnan(px) || std::isnan(py)) return s;
  // Far outside, every neighbour is padding; clamping keeps the integer conversion defined.
  px = std::clamp(px, T(-2), W + 1);
  py = std::clamp(py, T(-2), H + 1);
  s.x0 = static_cast<int64_t>(std::floor(px));
  s.y0 = static_cast<int64_t>(std::floor(py));
  s.fx = px - T(s.x0);
  s.fy = py - T(s.y0);
  s.valid = true;
  return s;
}

template <class T>
T value_at(const GridSampleGeometry& g, const T* plane, int64_t x, int64_t y) {
  return x >= 0 && x < g.width && y >= 0 && y < g.height ? plane[y * g.width + x] : T(0);
}

template <class T>
void add_at(const GridSampleGeometry& g, T* plane, int64_t x, int64_t y, T v) {
  if (x >= 0 && x < g.width && y >= 0 && y < g.height) plane[y * g.width + x] += v;
}

}  // namespace

template <class T>
void grid_sample_forward(const GridSampleGeometry& g, const T* x, const T* grid, T* y) {
  const int64_t HW = g.height * g.width, OHW = g.out_height * g.out_width, C = g.channels;
  parallel_for(g.batch * OHW, 4 * C, [&](int64_t begin, int64_t end) {
    for (int64_t no = begin; no < end; ++no) {
      const int64_t n = no / OHW, o = no % OHW;
      const T* gxy = grid + no * 2;
      const SamplePoint<T> s = locate(g, gxy[0], gxy[1]);
      for (int64_t c = 0; c < C; ++c) {
        const T* plane = x + (n * C + c) * HW;
        T v = 0;
        if (s.valid)
          v = (value_at(g, plane, s.x0, s.y0) * (1 - s.fx) + value_at(g, plane, s.x0 + 1, s.y0) * s.fx) * (1 - s.fy) +
              (value_at(g, plane, s.x0, s.y0 + 1) * (1 - s.fx) + value_at(g, plane, s.x0 + 1, s.y0 + 1) * s.fx) * s.fy;
        y[(n * C + c) * OHW + o] = v;
      }
    }
  });
}

template <class T>
void grid_sample_backward(const GridSampleGeometry& g, const T* dy, const T* x, const T* grid, T* dx, T* dgrid) {
  const int64_t HW = g.height * g.width, OHW = g.out_height * g.out_width, C = g.channels;
  // Parallel over images only: the scatter into dx of one image crosses output positions.
  parallel_for(g.batch, 4 * C * OHW, [&](int64_t begin, int64_t end) {
    for (int64_t n = begin; n < end; ++n) {
      if (dx) std::fill_n(dx + n * C * HW, C * HW, T(0));
      for (int64_t o = 0; o < OHW; ++o) {
        const T* gxy = grid + (n * OHW + o) * 2;
        const SamplePoint<T> s = locate(g, gxy[0], gxy[1]);
        T dfx = 0, dfy = 0;  // gradient with respect to the fractions
        for (int64_t c = 0; s.valid && c < C; ++c) {
          const T go = dy[(n * C + c) * OHW + o];
          if (dx) {
            T* plane = dx + (n * C + c) * HW;
            add_at(g, plane, s.x0, s.y0, go * (1 - s.fx) * (1 - s.fy));
            add_at(g, plane, s.x0 + 1, s.y0, go * s.fx * (1 - s.fy));
            add_at(g, plane, s.x0, s.y0 + 1, go * (1 - s.fx) * s.fy);
            add_at(g, plane, s.x0 + 1, s.y0 + 1, go * s.fx * s.fy);
          }
          if (dgrid) {
            const T* plane = x + (n * C + c) * HW;
            const T v00 = value_at(g, plane, s.x0, s.y0), v10 = value_at(g, plane, s.x0 + 1, s.y0);
            const T v01 = value_at(g, plane, s.x0, s.y0 + 1), v11 = value_at(g, plane, s.x0 + 1, s.y0 + 1);
            dfx += go * ((v10 - v00) * (1 - s.fy) + (v11 - v01) * s.fy);
            dfy += go * ((v01 - v00) * (1 - s.fx) + (v11 - v10) * s.fx);
          }
        }
        if (dgrid) {
          dgrid[(n * OHW + o) * 2] = dfx * s.dpos_x;
          dgrid[(n * OHW + o) * 2 + 1] = dfy * s.dpos_y;
        }
      }
    }
  });
}

#define RAG6D_INSTANTIATE(T)                                                                                        \
  template void resample_forward<T>(int64_t, int64_t, int64_t, const ResampleAxis&, const ResampleAxis&, const T*,  \
                                    T*);                                                                            \
  template void resample_backward<T>(int64_t, int64_t, int64_t, const ResampleAxis&, const ResampleAxis&, const T*, \
                                     T*);                                                                           \
  template void grid_sample_forward<T>(const GridSampleGeometry&, const T*, const T*, T*);                          \
  template void grid_sample_backward<T>(const GridSampleGeometry&, const T*, const T*, const T*, T*, T*);
RAG6D_INSTANTIATE(float)
RAG6D_INSTANTIATE(double)
#undef RAG6D_INSTANTIATE

}  // namespace rag6d
