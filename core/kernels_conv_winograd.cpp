// F(2x2, 3x3) Winograd convolution (see core/kernels_conv_winograd.h). The output is cut into 2x2
// tiles; a work item is one image and a band of tile rows whose transformed input V (16, C, tiles)
// and product M (16, O, tiles) fit in the L2 cache. Per item: copy the band's input rows, zero-
// padded, into a buffer; transform it to V; 16 GEMMs M[xi] = U[xi] V[xi] with the transformed
// weights U (16, O, C); transform M back to the output rows. The weight gradient transforms the
// output gradient the adjoint way (dM = A dY A^T), sums dU[xi] = dM[xi] V[xi]^T over the items and
// maps dU back to 3x3 (G^T dU G).
//   B^T = [1 0 -1 0; 0 1 1 0; 0 -1 1 0; 0 1 0 -1], G = [1 0 0; .5 .5 .5; .5 -.5 .5; 0 0 1],
//   A^T = [1 1 1 0; 0 1 -1 -1].
#include "core/kernels_conv_winograd.h"

#include <algorithm>
#include <cstring>
#include <utility>

#include "core/gemm.h"
#include "core/kernels_conv_work.h"
#include "core/parallel.h"

namespace rag6d {

namespace {

using conv_work::for_items;
using conv_work::scratch;
using conv_work::spread_over_threads;

constexpr int kPoints = 16;  // the 4x4 transformed tile
// Where Winograd beats the implicit im2col (fwd + bwd, measured with rag6d-bench on 1 thread):
// with 16 or 32 channels the transforms and the GEMMs' short K cost more than the 2.25x fewer
// multiply-adds save (1.3-1.7x slower); with 64 and more it wins from about 1000 tiles on (64
// channels: 0.76x at 3136 tiles, level at 1024, 1.1x slower at 256, where the weight transform
// is not amortised; 192 -> 96 channels at 1568 tiles: 0.69x).
constexpr int64_t kMinChannels = 64;
constexpr int64_t kMinTiles = 1024;

// ---- vectors of kLanes<T> tiles (GCC/Clang vector extensions, 32 bytes: AVX registers or what
// the target has). The transforms run on L tiles of one tile row at a time; the 4x4 input tile
// of tile x starts at column 2x, so deinterleaving 2L columns gives column 0 / 1 of L tiles.

template <class T>
constexpr int kLanes = 32 / int(sizeof(T));
template <class T>
struct VecOf {
  typedef T type __attribute__((vector_size(32)));
};
template <class T>
using Vec = typename VecOf<T>::type;
template <class T>
using LaneIndex = std::make_integer_sequence<int, kLanes<T>>;

template <class T>
Vec<T> load(const T* p) {
  Vec<T> v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class T>
void store(T* p, Vec<T> v) {
  std::memcpy(p, &v, sizeof v);
}
template <class T>
Vec<T> splat(T x) {
  return Vec<T>{} + x;
}

// even[k] = p[2k], odd[k] = p[2k + 1] for k < L.
template <class T, int... I>
void deinterleave(const T* p, Vec<T>& even, Vec<T>& odd, std::integer_sequence<int, I...>) {
  const Vec<T> a = load(p), b = load(p + kLanes<T>);
  even = __builtin_shufflevector(a, b, (2 * I)...);
  odd = __builtin_shufflevector(a, b, (2 * I + 1)...);
}
// p[2k] = even[k], p[2k + 1] = odd[k] for k < L.
template <class T, int... I>
void interleave(T* p, Vec<T> even, Vec<T> odd, std::integer_sequence<int, I...>) {
  constexpr int L = kLanes<T>;
  store(p, Vec<T>(__builtin_shufflevector(even, odd, (I / 2 + (I % 2) * L)...)));
  store(p + L, Vec<T>(__builtin_shufflevector(even, odd, ((I + L) / 2 + (I % 2) * L)...)));
}

// The tiling of one convolution's output into 2x2 tiles, and its bands of tile rows.
struct Tiles {
  int64_t rows, cols;    // tiles per image, down and across (cols >= kLanes)
  int64_t band_rows;     // tile rows per work item
  int64_t bands;         // per image
  int64_t buffer_width;  // of the padded input rows: 2 cols + 2
  int64_t per_band() const { return band_rows * cols; }
};

template <class T>
Tiles tiles_of(const ConvGeometry& g) {
  Tiles t;
  t.rows = (g.out_height + 1) / 2;
  t.cols = (g.out_width + 1) / 2;
  t.buffer_width = 2 * t.cols + 2;
  // V and M of one band: 16 (C + O) values per tile.
  const int64_t per_tile_bytes = kPoints * (g.channels + g.out_channels) * int64_t(sizeof(T));
  const int64_t fit_rows = std::max<int64_t>(1, conv_work::kTileBytes / (per_tile_bytes * t.cols));
  t.bands = (t.rows + fit_rows - 1) / fit_rows;
  t.band_rows = (t.rows + t.bands - 1) / t.bands;  // equal bands: the last one is not a sliver
  t.bands = (t.rows + t.band_rows - 1) / t.band_rows;
  return t;
}

// Calls f(first tile) for vectors of L tiles covering a tile row, [0, cols); the last one ends at
// the row's end and may overlap the one before (it recomputes the same values).
template <class T, class F>
void for_each_chunk(const Tiles& t, F&& f) {
  for (int64_t tc = 0; tc < t.cols; tc += kLanes<T>) f(std::min<int64_t>(tc, t.cols - kLanes<T>));
}

// ---- transforms

// U[xi][o][c] = (G g G^T)[xi] for every 3x3 kernel g = weight[o][c].
template <class T>
void transform_weight(const ConvGeometry& g, const T* weight, T* U) {
  const int64_t C = g.channels, O = g.out_channels, plane = O * C;
  parallel_for(plane, 64, [&](int64_t begin, int64_t end) {
    for (int64_t oc = begin; oc < end; ++oc) {
      const T* k = weight + oc * 9;
      T rows[4][3];  // G g
      for (int j = 0; j < 3; ++j) {
        rows[0][j] = k[j];
        rows[1][j] = T(0.5) * (k[j] + k[3 + j] + k[6 + j]);
        rows[2][j] = T(0.5) * (k[j] - k[3 + j] + k[6 + j]);
        rows[3][j] = k[6 + j];
      }
      for (int i = 0; i < 4; ++i) {  // (G g) G^T
        const T* r = rows[i];
        U[(4 * i + 0) * plane + oc] = r[0];
        U[(4 * i + 1) * plane + oc] = T(0.5) * (r[0] + r[1] + r[2]);
        U[(4 * i + 2) * plane + oc] = T(0.5) * (r[0] - r[1] + r[2]);
        U[(4 * i + 3) * plane + oc] = r[2];
      }
    }
  });
}

// weight[o][c] = G^T dU[.][o][c] G, the adjoint of transform_weight.
template <class T>
void untransform_weight_grad(const ConvGeometry& g, const T* dU, T* grad_weight) {
  const int64_t plane = g.out_channels * g.channels;
  parallel_for(plane, 64, [&](int64_t begin, int64_t end) {
    for (int64_t oc = begin; oc < end; ++oc) {
      T u[4][4];
      for (int xi = 0; xi < kPoints; ++xi) u[xi / 4][xi % 4] = dU[xi * plane + oc];
      T rows[3][4];  // G^T dU
      for (int j = 0; j < 4; ++j) {
        const T half_sum = T(0.5) * (u[1][j] + u[2][j]);
        rows[0][j] = u[0][j] + half_sum;
        rows[1][j] = T(0.5) * (u[1][j] - u[2][j]);
        rows[2][j] = half_sum + u[3][j];
      }
      T* k = grad_weight + oc * 9;
      for (int i = 0; i < 3; ++i) {  // (G^T dU) G
        const T* r = rows[i];
        const T half_sum = T(0.5) * (r[1] + r[2]);
        k[3 * i + 0] = r[0] + half_sum;
        k[3 * i + 1] = T(0.5) * (r[1] - r[2]);
        k[3 * i + 2] = half_sum + r[3];
      }
    }
  });
}

// The input rows of band `band` of one image, zero-padded: buffer (C, 2 band_rows + 2, width),
// buffer row r holding image row 2 (first tile row) + r - pad_h, column x image column x - pad_w.
template <class T>
void copy_band_input(const ConvGeometry& g, const Tiles& t, const T* image, int64_t band, T* buffer) {
  const int64_t height = 2 * t.band_rows + 2, width = t.buffer_width;
  const int64_t top = 2 * band * t.band_rows - g.pad_h;
  const int64_t x0 = std::min(g.pad_w, width), x1 = std::clamp(g.pad_w + g.width, x0, width);
  for (int64_t c = 0; c < g.channels; ++c)
    for (int64_t r = 0; r < height; ++r) {
      T* row = buffer + (c * height + r) * width;
      const int64_t ih = top + r;
      if (ih < 0 || ih >= g.height) {
        std::fill_n(row, width, T(0));
        continue;
      }
      std::fill_n(row, x0, T(0));
      std::copy_n(image + (c * g.height + ih) * g.width + (x0 - g.pad_w), x1 - x0, row + x0);
      std::fill_n(row + x1, width - x1, T(0));
    }
}

// V[xi][c][tile] = (B^T d B)[xi] for the 4x4 input tile d of every tile of the band.
template <class T>
void transform_input(const ConvGeometry& g, const Tiles& t, const T* buffer, T* V) {
  const int64_t height = 2 * t.band_rows + 2, width = t.buffer_width, stride = g.channels * t.per_band();
  for (int64_t c = 0; c < g.channels; ++c)
    for (int64_t tr = 0; tr < t.band_rows; ++tr) {
      const T* rows = buffer + (c * height + 2 * tr) * width;
      T* v = V + c * t.per_band() + tr * t.cols;
      for_each_chunk<T>(t, [&](int64_t tc) {
        Vec<T> d[4][4];  // d[i][j]: row i, column j of L tiles' input tiles
        for (int i = 0; i < 4; ++i) {
          deinterleave(rows + i * width + 2 * tc, d[i][0], d[i][1], LaneIndex<T>{});
          deinterleave(rows + i * width + 2 * tc + 2, d[i][2], d[i][3], LaneIndex<T>{});
        }
        for (int j = 0; j < 4; ++j) {  // B^T d: rows 0-2, 1+2, 2-1, 1-3
          const Vec<T> r0 = d[0][j] - d[2][j], r1 = d[1][j] + d[2][j], r2 = d[2][j] - d[1][j], r3 = d[1][j] - d[3][j];
          d[0][j] = r0, d[1][j] = r1, d[2][j] = r2, d[3][j] = r3;
        }
        for (int i = 0; i < 4; ++i) {  // (B^T d) B: the same on the columns
          store(v + (4 * i + 0) * stride + tc, d[i][0] - d[i][2]);
          store(v + (4 * i + 1) * stride + tc, d[i][1] + d[i][2]);
          store(v + (4 * i + 2) * stride + tc, d[i][2] - d[i][1]);
          store(v + (4 * i + 3) * stride + tc, d[i][1] - d[i][3]);
        }
      });
    }
}

// out rows of the band = A^T M A per tile, plus bias, cropped to the output size.
template <class T>
void transform_output(const ConvGeometry& g, const Tiles& t, int64_t band, const T* M, const T* bias, T* out) {
  const int64_t stride = g.out_channels * t.per_band(), row_width = 2 * t.cols;
  T* pair = scratch<T, 4>(2 * row_width);  // two output rows, uncropped
  for (int64_t o = 0; o < g.out_channels; ++o) {
    const Vec<T> b = splat(bias ? bias[o] : T(0));
    for (int64_t tr = 0; tr < t.band_rows; ++tr) {
      const int64_t oh = 2 * (band * t.band_rows + tr);
      if (oh >= g.out_height) break;
      const T* m = M + o * t.per_band() + tr * t.cols;
      for_each_chunk<T>(t, [&](int64_t tc) {
        Vec<T> s[2][4];  // A^T M: rows 0+1+2, 1-2-3
        for (int j = 0; j < 4; ++j) {
          const Vec<T> m0 = load(m + (0 + j) * stride + tc), m1 = load(m + (4 + j) * stride + tc);
          const Vec<T> m2 = load(m + (8 + j) * stride + tc), m3 = load(m + (12 + j) * stride + tc);
          s[0][j] = m0 + m1 + m2;
          s[1][j] = m1 - m2 - m3;
        }
        for (int i = 0; i < 2; ++i)  // (A^T M) A, plus bias: output columns 2 tc and 2 tc + 1
          interleave(pair + i * row_width + 2 * tc, s[i][0] + s[i][1] + s[i][2] + b, s[i][1] - s[i][2] - s[i][3] + b,
                     LaneIndex<T>{});
      });
      T* dst = out + (o * g.out_height + oh) * g.out_width;
      std::copy_n(pair, g.out_width, dst);
      if (oh + 1 < g.out_height) std::copy_n(pair + row_width, g.out_width, dst + g.out_width);
    }
  }
}

// dM[xi][o][tile] = (A dY A^T)[xi] for the 2x2 output-gradient tile dY of every tile of the band
// (zero beyond the output), the adjoint of transform_output.
template <class T>
void transform_output_grad(const ConvGeometry& g, const Tiles& t, int64_t band, const T* grad_out, T* dM) {
  const int64_t stride = g.out_channels * t.per_band(), row_width = 2 * t.cols;
  T* pair = scratch<T, 4>(2 * row_width);
  for (int64_t o = 0; o < g.out_channels; ++o)
    for (int64_t tr = 0; tr < t.band_rows; ++tr) {
      const int64_t oh = 2 * (band * t.band_rows + tr);
      T* m = dM + o * t.per_band() + tr * t.cols;
      // Zero beyond the output (the band's last tile rows, an odd last column).
      std::fill_n(pair, 2 * row_width, T(0));
      const T* src = grad_out + (o * g.out_height + oh) * g.out_width;
      if (oh < g.out_height) std::copy_n(src, g.out_width, pair);
      if (oh + 1 < g.out_height) std::copy_n(src + g.out_width, g.out_width, pair + row_width);
      for_each_chunk<T>(t, [&](int64_t tc) {
        Vec<T> e[4][2];  // A dY: rows y0, y0 + y1, y0 - y1, -y1
        deinterleave(pair + 2 * tc, e[0][0], e[0][1], LaneIndex<T>{});
        Vec<T> y1[2];
        deinterleave(pair + row_width + 2 * tc, y1[0], y1[1], LaneIndex<T>{});
        for (int j = 0; j < 2; ++j) {
          e[1][j] = e[0][j] + y1[j];
          e[2][j] = e[0][j] - y1[j];
          e[3][j] = -y1[j];
        }
        for (int i = 0; i < 4; ++i) {  // (A dY) A^T on the columns the same way
          store(m + (4 * i + 0) * stride + tc, e[i][0]);
          store(m + (4 * i + 1) * stride + tc, e[i][0] + e[i][1]);
          store(m + (4 * i + 2) * stride + tc, e[i][0] - e[i][1]);
          store(m + (4 * i + 3) * stride + tc, -e[i][1]);
        }
      });
    }
}

// The transformed input of one item (image n, band) in the running thread's buffer.
template <class T>
const T* transformed_band(const ConvGeometry& g, const Tiles& t, const T* image, int64_t n, int64_t band) {
  T* buffer = scratch<T, 2>(g.channels * (2 * t.band_rows + 2) * t.buffer_width);
  copy_band_input(g, t, image + n * g.channels * g.image_size(), band, buffer);
  T* V = scratch<T, 3>(kPoints * g.channels * t.per_band());
  transform_input(g, t, buffer, V);
  return V;
}

}  // namespace

bool winograd_fits(const ConvGeometry& g) {
  return g.kernel_h == 3 && g.kernel_w == 3 && g.stride_h == 1 && g.stride_w == 1 && g.dilation_h == 1 &&
         g.dilation_w == 1 && g.groups == 1 && g.out_height == g.height + 2 * g.pad_h - 2 &&
         g.out_width == g.width + 2 * g.pad_w - 2 && g.out_height > 0 &&
         g.out_width >= 2 * kLanes<float> - 1;  // a tile row fills a vector
}

bool winograd_applies(const ConvGeometry& g) {
  const int64_t tiles = g.batch * ((g.out_height + 1) / 2) * ((g.out_width + 1) / 2);
  return winograd_fits(g) && std::min(g.channels, g.out_channels) >= kMinChannels && tiles >= kMinTiles;
}

template <class T>
void winograd_forward(const ConvGeometry& g, const T* image, const T* weight, const T* bias, T* out) {
  const Tiles t = tiles_of<T>(g);
  const int64_t C = g.channels, O = g.out_channels, P = t.per_band();
  T* U = scratch<T, 6>(kPoints * O * C);  // reused: no fresh pages per call
  transform_weight(g, weight, U);
  // Each point's weights are packed for the GEMM once here, not once per band: a band can be a
  // single tile row, and packing per band was 7% of the paper.json forward (perf).
  const int64_t packed_size = gemm_packed_a_size<T>(O, C);
  T* packed = scratch<T, 7>(kPoints * packed_size);
  parallel_for(kPoints, O * C, [&](int64_t begin, int64_t end) {
    for (int64_t xi = begin; xi < end; ++xi) pack_gemm_a<T>(false, O, C, U + xi * O * C, C, packed + xi * packed_size);
  });
  const int64_t items = g.batch * t.bands;
  for_items(items, spread_over_threads(items, g), 4 * num_threads(), [&](int64_t, int64_t i) {
    const int64_t n = i / t.bands, band = i % t.bands;
    const T* V = transformed_band(g, t, image, n, band);
    T* M = scratch<T, 5>(kPoints * O * P);
    for (int xi = 0; xi < kPoints; ++xi)
      gemm_packed_a<T>(O, P, C, T(1), packed + xi * packed_size, false, V + xi * C * P, P, T(0), M + xi * O * P, P);
    transform_output(g, t, band, M, bias, out + n * O * g.out_size());
  });
}

template <class T>
void winograd_backward_weight(const ConvGeometry& g, const T* image, const T* grad_out, T* grad_weight) {
  const Tiles t = tiles_of<T>(g);
  const int64_t C = g.channels, O = g.out_channels, P = t.per_band(), size = kPoints * O * C;
  const int64_t items = g.batch * t.bands;
  const bool spread = spread_over_threads(items, g);
  // One dU per chunk (one chunk per thread), summed in chunk order: the result does not depend
  // on the threads.
  const int64_t parts = spread ? num_threads() : 1;
  T* dU = scratch<T, 6>(parts * size);  // reused: no fresh pages per call
  std::fill_n(dU, parts * size, T(0));
  for_items(items, spread, parts, [&](int64_t chunk, int64_t i) {
    const int64_t n = i / t.bands, band = i % t.bands;
    const T* V = transformed_band(g, t, image, n, band);
    T* dM = scratch<T, 5>(kPoints * O * P);
    transform_output_grad(g, t, band, grad_out + n * O * g.out_size(), dM);
    T* du = dU + chunk * size;
    for (int xi = 0; xi < kPoints; ++xi)
      gemm<T>(false, true, O, C, P, T(1), dM + xi * O * P, P, V + xi * C * P, P, T(1), du + xi * O * C, C);
  });
  for (int64_t part = 1; part < parts; ++part)
    for (int64_t j = 0; j < size; ++j) dU[j] += dU[part * size + j];
  untransform_weight_grad(g, dU, grad_weight);
}

#define RAG6D_INSTANTIATE(T)                                                                \
  template void winograd_forward<T>(const ConvGeometry&, const T*, const T*, const T*, T*); \
  template void winograd_backward_weight<T>(const ConvGeometry&, const T*, const T*, T*);
RAG6D_INSTANTIATE(float)
RAG6D_INSTANTIATE(double)
#undef RAG6D_INSTANTIATE

}  // namespace rag6d
