// Convolution as im2col + GEMM. The output columns (pixels) of every image are cut into tiles
// whose im2col block fits in the L2 cache; a work item is one (image, group, tile). With enough
// items they are spread over the threads (core/parallel.h), each thread with its own im2col
// buffer and single-threaded GEMMs; with few items they run in order and each GEMM uses every
// thread (never both).
// A pointwise convolution (1x1, stride 1, no padding) multiplies the image itself, without im2col;
// other stride-1 convolutions use an implicit im2col (below) that copies the image once, padded;
// 3x3 stride-1 ones with enough channels run Winograd's F(2x2, 3x3) (core/kernels_conv_winograd.h);
// images with few output pixels share their GEMMs (several images per item, below).
#include <algorithm>
#include <vector>

#include "core/gemm.h"
#include "core/kernels_conv.h"
#include "core/kernels_conv_winograd.h"
#include "core/kernels_conv_work.h"
#include "core/parallel.h"

namespace rag6d {

namespace {

using conv_work::for_items;
using conv_work::kTileBytes;
using conv_work::scratch;
using conv_work::spread_over_threads;

constexpr int64_t kMinTileColumns = 64;  // below this the GEMMs get too thin

// ---- tiles of output columns

struct Tiling {
  int64_t columns = 1;  // per tile
  int64_t count = 1;
};

template <class T>
Tiling tile_columns(const ConvGeometry& g) {
  const int64_t total = std::max<int64_t>(g.out_size(), 1);
  const int64_t fit = kTileBytes / static_cast<int64_t>(g.patch_size() * sizeof(T));
  const int64_t widest = std::min(total, std::max(kMinTileColumns, fit));
  const int64_t count = (total + widest - 1) / widest;
  return {(total + count - 1) / count, count};  // equal widths, so the last tile is not a sliver
}

// One work item: image n, group, and the column range [p0, p1) of one tile.
struct Item {
  int64_t n, group, p0, p1;
};

Item item_at(const ConvGeometry& g, const Tiling& t, int64_t i) {
  const int64_t tile = i % t.count, ng = i / t.count;
  const int64_t p0 = tile * t.columns;
  return {ng / g.groups, ng % g.groups, p0, std::min(p0 + t.columns, g.out_size())};
}

// ---- im2col and its adjoint col2im

// Within one im2col row (one channel and kernel tap), the outputs ow of output row oh that read
// the image: [0, zeros_before) read padding, then `valid` read image pixels (from `pixel`, every
// stride_w), then zeros_after read padding again.
struct Segment {
  int64_t col;  // column of the segment's first output within the tile
  int64_t zeros_before, valid, zeros_after;
  int64_t pixel;  // image offset read by the first valid output (0 when none is valid)
};

// Calls f(row, segment) for every im2col row of one group and every output row in [p0, p1).
template <class F>
void for_each_segment(const ConvGeometry& g, int64_t p0, int64_t p1, F&& f) {
  const int64_t ow_count = g.out_width;
  for (int64_t c = 0; c < g.group_channels(); ++c)
    for (int64_t kh = 0; kh < g.kernel_h; ++kh)
      for (int64_t kw = 0; kw < g.kernel_w; ++kw) {
        const int64_t row = (c * g.kernel_h + kh) * g.kernel_w + kw;
        const int64_t off_h = kh * g.dilation_h - g.pad_h, off_w = kw * g.dilation_w - g.pad_w;
        // Outputs ow whose input column ow * stride + off_w lies inside the image.
        const int64_t first = off_w >= 0 ? 0 : (-off_w + g.stride_w - 1) / g.stride_w;
        const int64_t last = off_w >= g.width ? 0 : (g.width - 1 - off_w) / g.stride_w + 1;
        for (int64_t oh = p0 / ow_count; oh * ow_count < p1; ++oh) {
          const int64_t ow0 = std::max(p0 - oh * ow_count, int64_t(0));
          const int64_t ow1 = std::min(p1 - oh * ow_count, ow_count);
          const int64_t ih = oh * g.stride_h + off_h;
          int64_t b = ow1, e = ow1;  // a padding row: nothing valid
          if (ih >= 0 && ih < g.height) {
            b = std::clamp(first, ow0, ow1);
            e = std::clamp(last, b, ow1);
          }
          const int64_t pixel = e > b ? c * g.image_size() + ih * g.width + b * g.stride_w + off_w : 0;
          f(row, Segment{oh * ow_count + ow0 - p0, b - ow0, e - b, ow1 - e, pixel});
        }
      }
}

// col (patch_size, p1 - p0; rows ld apart) = the image patches of output columns [p0, p1); image
// is one group.
template <class T>
void im2col(const ConvGeometry& g, const T* image, int64_t p0, int64_t p1, T* col, int64_t ld) {
  const int64_t stride = g.stride_w;
  for_each_segment(g, p0, p1, [&](int64_t row, const Segment& s) {
    T* out = col + row * ld + s.col;
    std::fill_n(out, s.zeros_before, T(0));
    out += s.zeros_before;
    const T* in = image + s.pixel;
    if (stride == 1)
      std::copy_n(in, s.valid, out);
    else
      for (int64_t i = 0; i < s.valid; ++i) out[i] = in[i * stride];
    std::fill_n(out + s.valid, s.zeros_after, T(0));
  });
}

// image += the adjoint of im2col applied to col (patch_size, p1 - p0; rows ld apart).
template <class T>
void col2im(const ConvGeometry& g, const T* col, int64_t p0, int64_t p1, T* image, int64_t ld) {
  const int64_t stride = g.stride_w;
  for_each_segment(g, p0, p1, [&](int64_t row, const Segment& s) {
    const T* in = col + row * ld + s.col + s.zeros_before;
    T* out = image + s.pixel;
    for (int64_t i = 0; i < s.valid; ++i) out[i * stride] += in[i];
  });
}

// The GEMM operand holding the patches of one item: the image itself for a pointwise
// convolution, else the item's im2col block in `scratch`.
template <class T>
struct Patches {
  const T* data;
  int64_t ld;
};

template <class T>
Patches<T> patches(const ConvGeometry& g, const T* image_group, const Item& it, T* scratch) {
  if (g.pointwise()) return {image_group + it.p0, g.image_size()};
  im2col(g, image_group, it.p0, it.p1, scratch, it.p1 - it.p0);
  return {scratch, it.p1 - it.p0};
}

// Offsets of one (image, group) in the three arrays.
int64_t image_offset(const ConvGeometry& g, int64_t n, int64_t group) {
  return (n * g.channels + group * g.group_channels()) * g.image_size();
}
int64_t out_offset(const ConvGeometry& g, int64_t n, int64_t group) {
  return (n * g.out_channels + group * g.group_out_channels()) * g.out_size();
}
int64_t weight_offset(const ConvGeometry& g, int64_t group) { return group * g.group_out_channels() * g.patch_size(); }

// ---- stride 1: implicit im2col
// With stride 1, the im2col row of channel c and tap (kh, kw) is the zero-padded image shifted by
// the tap: on the padded grid (width Wp), output pixel (oh, ow) reads padded pixel
// (oh + kh dh, ow + kw dw), so that row is the padded plane read from offset kh dh Wp + kw dw on,
// at the grid's columns q = oh Wp + ow. The GEMM reads these rows in place (gemm_rows_b) and the
// columns with ow >= OW are dropped afterwards: the image is copied once instead of KH KW times.

// Stride 1, and every output pixel's taps inside the padded image (a conv_transpose2d with
// output_padding has a larger image than its output reads).
bool implicit_applies(const ConvGeometry& g) {
  return g.stride_h == 1 && g.stride_w == 1 && !g.pointwise() &&
         g.out_height + g.dilation_h * (g.kernel_h - 1) <= g.height + 2 * g.pad_h &&
         g.out_width + g.dilation_w * (g.kernel_w - 1) <= g.width + 2 * g.pad_w;
}

struct PaddedGrid {
  int64_t height, width;  // of the padded planes
  int64_t columns;        // q < columns covers every output pixel; (OH - 1) Wp + OW stays inside a plane
  int64_t plane() const { return height * width; }
};

PaddedGrid padded_grid(const ConvGeometry& g) {
  const int64_t Wp = g.width + 2 * g.pad_w;
  return {g.height + 2 * g.pad_h, Wp, (g.out_height - 1) * Wp + g.out_width};
}

// The zero-padded planes (Cg, Hp, Wp) of one group of one image: the image itself when unpadded.
template <class T>
const T* padded_planes(const ConvGeometry& g, const PaddedGrid& grid, const T* image_group, T* buffer) {
  if (g.pad_h == 0 && g.pad_w == 0) return image_group;
  std::fill_n(buffer, g.group_channels() * grid.plane(), T(0));
  for (int64_t c = 0; c < g.group_channels(); ++c)
    for (int64_t h = 0; h < g.height; ++h)
      std::copy_n(image_group + (c * g.height + h) * g.width, g.width,
                  buffer + c * grid.plane() + (h + g.pad_h) * grid.width + g.pad_w);
  return buffer;
}

// rows[(c KH + kh) KW + kw] = the implicit im2col row of channel c and tap (kh, kw).
template <class T>
void tap_rows(const ConvGeometry& g, const PaddedGrid& grid, const T* planes, const T** rows) {
  for (int64_t c = 0; c < g.group_channels(); ++c)
    for (int64_t kh = 0; kh < g.kernel_h; ++kh)
      for (int64_t kw = 0; kw < g.kernel_w; ++kw)
        *rows++ = planes + c * grid.plane() + kh * g.dilation_h * grid.width + kw * g.dilation_w;
}

// The implicit im2col rows of one (image, group) in the running thread's buffers.
template <class T>
const T* const* implicit_patches(const ConvGeometry& g, const PaddedGrid& grid, const T* image_group) {
  const T* planes = padded_planes(g, grid, image_group, scratch<T, 0>(g.group_channels() * grid.plane()));
  const T** rows = scratch<const T*, 0>(g.patch_size());
  tap_rows(g, grid, planes, rows);
  return rows;
}

// Calls f(compact, on_grid): the offsets of each output row (o, oh) in a compact (Og, OH, OW)
// array and on the padded grid (Og, Q).
template <class F>
void for_each_output_row(const ConvGeometry& g, const PaddedGrid& grid, F&& f) {
  for (int64_t o = 0; o < g.group_out_channels(); ++o)
    for (int64_t oh = 0; oh < g.out_height; ++oh)
      f((o * g.out_height + oh) * g.out_width, o * grid.columns + oh * grid.width);
}

// out (Og, OH, OW) = conv(image, weight) of one (image, group): the GEMM on the padded grid into
// a buffer, then the output pixels out of it.
template <class T>
void implicit_forward_item(const ConvGeometry& g, const PaddedGrid& grid, const T* image_group, const T* weight_group,
                           const T* bias_group, T* out_group) {
  const int64_t R = g.patch_size(), Og = g.group_out_channels(), Q = grid.columns;
  T* on_grid = scratch<T, 1>(Og * Q);
  gemm_rows_b<T>(false, false, Og, Q, R, T(1), weight_group, R, implicit_patches(g, grid, image_group), T(0), on_grid,
                 Q, GemmBias<T>{bias_group, nullptr});
  for_each_output_row(
      g, grid, [&](int64_t compact, int64_t on) { std::copy_n(on_grid + on, g.out_width, out_group + compact); });
}

// bias (O) may be null.
template <class T>
void implicit_forward(const ConvGeometry& g, const T* image, const T* weight, const T* bias, T* out) {
  const PaddedGrid grid = padded_grid(g);
  const int64_t items = g.batch * g.groups;
  for_items(items, spread_over_threads(items, g), 4 * num_threads(), [&](int64_t, int64_t i) {
    const int64_t n = i / g.groups, group = i % g.groups;
    implicit_forward_item(g, grid, image + image_offset(g, n, group), weight + weight_offset(g, group),
                          bias ? bias + group * g.group_out_channels() : nullptr, out + out_offset(g, n, group));
  });
}

// The input gradient of a stride-1 convolution is the convolution of grad_out, padded by
// dilation (kernel - 1) - pad, with the kernel flipped and its channel axes swapped per group.
ConvGeometry adjoint_geometry(const ConvGeometry& g) {
  ConvGeometry a = g;
  a.channels = g.out_channels;
  a.height = g.out_height;
  a.width = g.out_width;
  a.out_channels = g.channels;
  a.out_height = g.height;
  a.out_width = g.width;
  a.pad_h = g.dilation_h * (g.kernel_h - 1) - g.pad_h;
  a.pad_w = g.dilation_w * (g.kernel_w - 1) - g.pad_w;
  return a;
}

bool adjoint_is_implicit(const ConvGeometry& g) {
  return g.stride_h == 1 && g.stride_w == 1 && g.pad_h <= g.dilation_h * (g.kernel_h - 1) &&
         g.pad_w <= g.dilation_w * (g.kernel_w - 1) && implicit_applies(adjoint_geometry(g));
}

// weight (O, Cg, KH, KW) -> flipped (C, Og, KH, KW): flipped[g Cg + c][o][kh][kw] = weight[g Og + o][c][-kh][-kw],
// in the running thread's buffer (reused: a fresh one per call would fault in its pages every step).
template <class T>
const T* adjoint_weight(const ConvGeometry& g, const T* weight) {
  const int64_t Cg = g.group_channels(), Og = g.group_out_channels(), taps = g.kernel_h * g.kernel_w;
  T* flipped = scratch<T, 7>(g.out_channels * g.patch_size());
  for (int64_t group = 0; group < g.groups; ++group)
    for (int64_t o = 0; o < Og; ++o)
      for (int64_t c = 0; c < Cg; ++c)
        for (int64_t t = 0; t < taps; ++t)
          flipped[(((group * Cg + c) * Og + o) * taps) + taps - 1 - t] = weight[((group * Og + o) * Cg + c) * taps + t];
  return flipped;
}

// grad W[group] += grad_out (Og, Q on the padded grid, zero off the output pixels) x rows^T.
template <class T>
void implicit_weight_item(const ConvGeometry& g, const PaddedGrid& grid, const T* image_group, const T* grad_out_group,
                          T* grad_weight_group) {
  const int64_t R = g.patch_size(), Og = g.group_out_channels(), Q = grid.columns;
  T* dy = scratch<T, 1>(Og * Q);
  std::fill_n(dy, Og * Q, T(0));
  for_each_output_row(
      g, grid, [&](int64_t compact, int64_t on) { std::copy_n(grad_out_group + compact, g.out_width, dy + on); });
  gemm_rows_b<T>(false, true, Og, R, Q, T(1), dy, Q, implicit_patches(g, grid, image_group), T(1), grad_weight_group,
                 R);
}

// The im2col path: one item per (image, group, tile of output columns).
template <class T>
void tiled_forward(const ConvGeometry& g, const T* image, const T* weight, const T* bias, T* out) {
  const Tiling tiling = tile_columns<T>(g);
  const int64_t items = g.batch * g.groups * tiling.count;
  const bool spread = spread_over_threads(items, g);
  const int64_t scratch_size = g.pointwise() ? 0 : g.patch_size() * tiling.columns;
  const int64_t R = g.patch_size(), Og = g.group_out_channels(), OHW = g.out_size();
  for_items(items, spread, 4 * num_threads(), [&](int64_t, int64_t i) {
    const Item it = item_at(g, tiling, i);
    const Patches<T> p = patches(g, image + image_offset(g, it.n, it.group), it, scratch<T>(scratch_size));
    gemm<T>(false, false, Og, it.p1 - it.p0, R, T(1), weight + weight_offset(g, it.group), R, p.data, p.ld, T(0),
            out + out_offset(g, it.n, it.group) + it.p0, OHW,
            GemmBias<T>{bias ? bias + it.group * Og : nullptr, nullptr});
  });
}

// ---- small images: several images per GEMM
// A GEMM per image is thin when an image has few output pixels (4 in the last ResNet stage of a
// 64-pixel crop), and it repacks the whole weight matrix for those few columns (the GEMM's A
// packing was 8% of the tiny.json training step). Here the im2col blocks of consecutive images sit
// side by side and one GEMM serves them all; a work item is one (block of images, group).

constexpr int64_t kBlockColumns = 256;  // output pixels per GEMM aimed at

bool blocks_apply(const ConvGeometry& g) { return g.batch > 1 && 2 * g.out_size() <= kBlockColumns; }

struct ImageBlocks {
  int64_t images = 1;  // per block
  int64_t count = 1;
};

ImageBlocks image_blocks(const ConvGeometry& g) {
  const int64_t wanted = std::clamp<int64_t>(kBlockColumns / std::max<int64_t>(g.out_size(), 1), 1, g.batch);
  const int64_t count = (g.batch + wanted - 1) / wanted;
  return {(g.batch + count - 1) / count, count};  // equal blocks, so the last is not a sliver
}

// Images [n0, n1) and one group.
struct BlockItem {
  int64_t n0, n1, group;
};

BlockItem block_item(const ConvGeometry& g, const ImageBlocks& b, int64_t i) {
  const int64_t n0 = i / g.groups * b.images;
  return {n0, std::min(g.batch, n0 + b.images), i % g.groups};
}

int64_t block_columns(const ConvGeometry& g, const BlockItem& it) { return (it.n1 - it.n0) * g.out_size(); }

// col (R, columns) = the im2col blocks of the item's images, side by side.
template <class T>
void block_im2col(const ConvGeometry& g, const T* image, const BlockItem& it, T* col) {
  const int64_t P = g.out_size(), cols = block_columns(g, it);
  for (int64_t n = it.n0; n < it.n1; ++n)
    im2col(g, image + image_offset(g, n, it.group), 0, P, col + (n - it.n0) * P, cols);
}

// f(in_block, in_array) for each of the item's (Og, OHW) planes of an output-side array: the
// plane's offsets in the item's (Og, columns) block and in the array.
template <class F>
void for_each_plane(const ConvGeometry& g, const BlockItem& it, F&& f) {
  const int64_t P = g.out_size(), cols = block_columns(g, it);
  for (int64_t n = it.n0; n < it.n1; ++n)
    for (int64_t o = 0; o < g.group_out_channels(); ++o)
      f(o * cols + (n - it.n0) * P, out_offset(g, n, it.group) + o * P);
}

// block (Og, columns) = the item's planes of the output-side array x.
template <class T>
void gather_block(const ConvGeometry& g, const T* x, const BlockItem& it, T* block) {
  for_each_plane(g, it, [&](int64_t in_block, int64_t in_x) { std::copy_n(x + in_x, g.out_size(), block + in_block); });
}

// f(item, columns) for every (block of images, group), spread over the threads when there are enough.
template <class F>
void for_block_items(const ConvGeometry& g, F&& f) {
  const ImageBlocks blocks = image_blocks(g);
  const int64_t items = blocks.count * g.groups;
  for_items(items, spread_over_threads(items, g), 4 * num_threads(), [&](int64_t, int64_t i) {
    const BlockItem it = block_item(g, blocks, i);
    f(it, block_columns(g, it));
  });
}

template <class T>
void blocked_forward(const ConvGeometry& g, const T* image, const T* weight, const T* bias, T* out) {
  const int64_t R = g.patch_size(), Og = g.group_out_channels(), P = g.out_size();
  for_block_items(g, [&](const BlockItem& it, int64_t cols) {
    T* col = scratch<T, 0>(R * cols);
    block_im2col(g, image, it, col);
    T* y = scratch<T, 1>(Og * cols);
    gemm<T>(false, false, Og, cols, R, T(1), weight + weight_offset(g, it.group), R, col, cols, T(0), y, cols,
            GemmBias<T>{bias ? bias + it.group * Og : nullptr, nullptr});
    for_each_plane(g, it, [&](int64_t in_block, int64_t in_out) { std::copy_n(y + in_block, P, out + in_out); });
  });
}

template <class T>
void blocked_backward_input(const ConvGeometry& g, const T* grad_out, const T* weight, T* grad_image) {
  const int64_t R = g.patch_size(), Og = g.group_out_channels(), P = g.out_size();
  for_block_items(g, [&](const BlockItem& it, int64_t cols) {
    T* dy = scratch<T, 1>(Og * cols);
    gather_block(g, grad_out, it, dy);
    T* dcol = scratch<T, 0>(R * cols);
    gemm<T>(true, false, R, cols, Og, T(1), weight + weight_offset(g, it.group), R, dy, cols, T(0), dcol, cols);
    for (int64_t n = it.n0; n < it.n1; ++n) {
      T* dx = grad_image + image_offset(g, n, it.group);
      std::fill_n(dx, g.group_channels() * g.image_size(), T(0));
      col2im(g, dcol + (n - it.n0) * P, 0, P, dx, cols);
    }
  });
}

// dw (Og, R) += the item's grad_out block x its im2col block^T.
template <class T>
void blocked_weight_item(const ConvGeometry& g, const T* image, const T* grad_out, const BlockItem& it, T* dw) {
  const int64_t cols = block_columns(g, it), R = g.patch_size(), Og = g.group_out_channels();
  T* dy = scratch<T, 1>(Og * cols);
  gather_block(g, grad_out, it, dy);
  T* col = scratch<T, 0>(R * cols);
  block_im2col(g, image, it, col);
  gemm<T>(false, true, Og, R, cols, T(1), dy, cols, col, cols, T(1), dw, R);
}

}  // namespace

// ---- forward: out[n, group] (Og, OHW) = W[group] (Og, R) x patches (R, OHW)

template <class T>
void conv2d_forward(const ConvGeometry& g, const T* image, const T* weight, const T* bias, T* out) {
  if (winograd_applies(g))
    winograd_forward(g, image, weight, bias, out);
  else if (blocks_apply(g))
    blocked_forward(g, image, weight, bias, out);
  else if (implicit_applies(g))
    implicit_forward(g, image, weight, bias, out);
  else
    tiled_forward(g, image, weight, bias, out);
}

// ---- backward input: patches' gradient (R, OHW) = W[group]^T (R, Og) x grad_out (Og, OHW), then col2im

template <class T>
void conv2d_backward_input(const ConvGeometry& g, const T* grad_out, const T* weight, T* grad_image) {
  if (blocks_apply(g)) {
    blocked_backward_input(g, grad_out, weight, grad_image);
    return;
  }
  if (adjoint_is_implicit(g)) {
    // The input gradient is the convolution of grad_out with the flipped kernel.
    const ConvGeometry a = adjoint_geometry(g);
    const T* flipped = adjoint_weight(g, weight);
    if (winograd_applies(a))
      winograd_forward<T>(a, grad_out, flipped, nullptr, grad_image);
    else
      implicit_forward<T>(a, grad_out, flipped, nullptr, grad_image);
    return;
  }
  const Tiling tiling = tile_columns<T>(g);
  const int64_t R = g.patch_size(), Og = g.group_out_channels(), OHW = g.out_size(), HW = g.image_size();
  // Pointwise tiles write disjoint pixels; otherwise the tiles of an image overlap through col2im
  // and one item owns the whole (image, group).
  const int64_t tiles_per_item = g.pointwise() ? 1 : tiling.count;
  const int64_t items = g.batch * g.groups * (tiling.count / tiles_per_item);
  const bool spread = spread_over_threads(items, g);
  const int64_t scratch_size = g.pointwise() ? 0 : R * tiling.columns;
  for_items(items, spread, 4 * num_threads(), [&](int64_t, int64_t i) {
    const Item first = item_at(g, tiling, i * tiles_per_item);
    T* dx = grad_image + image_offset(g, first.n, first.group);
    const T* w = weight + weight_offset(g, first.group);
    const T* dy = grad_out + out_offset(g, first.n, first.group);
    if (g.pointwise()) {
      gemm<T>(true, false, R, first.p1 - first.p0, Og, T(1), w, R, dy + first.p0, OHW, T(0), dx + first.p0, HW);
      return;
    }
    T* dcol = scratch<T>(scratch_size);
    std::fill_n(dx, g.group_channels() * HW, T(0));
    for (int64_t t = 0; t < tiles_per_item; ++t) {
      const Item it = item_at(g, tiling, i * tiles_per_item + t);
      const int64_t cols = it.p1 - it.p0;
      gemm<T>(true, false, R, cols, Og, T(1), w, R, dy + it.p0, OHW, T(0), dcol, cols);
      col2im(g, dcol, it.p0, it.p1, dx, cols);
    }
  });
}

// ---- backward weight: grad W[group] (Og, R) += grad_out (Og, OHW) x patches^T (OHW, R)

template <class T>
void conv2d_backward_weight(const ConvGeometry& g, const T* image, const T* grad_out, T* grad_weight) {
  if (winograd_applies(g)) {
    winograd_backward_weight(g, image, grad_out, grad_weight);
    return;
  }
  // One item per (block of images, group), or per (image, group) on the implicit im2col, else per
  // im2col tile.
  const bool blocked = blocks_apply(g), implicit = !blocked && implicit_applies(g);
  const ImageBlocks blocks = blocked ? image_blocks(g) : ImageBlocks{};
  const Tiling tiling = implicit || blocked ? Tiling{} : tile_columns<T>(g);
  const PaddedGrid grid = implicit ? padded_grid(g) : PaddedGrid{};
  const int64_t items = blocked ? blocks.count * g.groups : g.batch * g.groups * tiling.count;
  const bool spread = spread_over_threads(items, g);
  const int64_t R = g.patch_size(), Og = g.group_out_channels(), OHW = g.out_size();
  const int64_t weight_size = g.out_channels * R;
  const int64_t scratch_size = g.pointwise() || implicit || blocked ? 0 : R * tiling.columns;
  // Spread items accumulate into one buffer per chunk (one chunk per thread: the buffers are
  // weight-sized), summed in chunk order, so the result does not depend on the threads.
  const int64_t parts = spread ? num_threads() : 1;
  std::vector<T> partial(spread ? parts * weight_size : 0, T(0));
  std::fill_n(grad_weight, weight_size, T(0));
  for_items(items, spread, parts, [&](int64_t chunk, int64_t i) {
    T* dw = spread ? partial.data() + chunk * weight_size : grad_weight;
    if (blocked) {
      const BlockItem it = block_item(g, blocks, i);
      blocked_weight_item(g, image, grad_out, it, dw + weight_offset(g, it.group));
      return;
    }
    if (implicit) {
      const int64_t n = i / g.groups, group = i % g.groups;
      implicit_weight_item(g, grid, image + image_offset(g, n, group), grad_out + out_offset(g, n, group),
                           dw + weight_offset(g, group));
      return;
    }
    const Item it = item_at(g, tiling, i);
    const Patches<T> p = patches(g, image + image_offset(g, it.n, it.group), it, scratch<T>(scratch_size));
    gemm<T>(false, true, Og, R, it.p1 - it.p0, T(1), grad_out + out_offset(g, it.n, it.group) + it.p0, OHW, p.data,
            p.ld, T(1), dw + weight_offset(g, it.group), R);
  });
  if (!spread) return;
  parallel_for(weight_size, parts, [&](int64_t begin, int64_t end) {
    for (int64_t j = begin; j < end; ++j) {
      T s = 0;
      for (int64_t t = 0; t < parts; ++t) s += partial[t * weight_size + j];
      grad_weight[j] = s;
    }
  });
}

// ---- bias

template <class T>
void add_channel_bias(int64_t batch, int64_t channels, int64_t spatial, const T* bias, T* x) {
  parallel_for(batch * channels, spatial, [&](int64_t begin, int64_t end) {
    for (int64_t nc = begin; nc < end; ++nc) {
      const T b = bias[nc % channels];
      T* row = x + nc * spatial;
      for (int64_t s = 0; s < spatial; ++s) row[s] += b;
    }
  });
}

template <class T>
void channel_bias_backward(int64_t batch, int64_t channels, int64_t spatial, const T* grad, T* grad_bias) {
  parallel_for(channels, batch * spatial, [&](int64_t begin, int64_t end) {
    for (int64_t c = begin; c < end; ++c) {
      double s = 0;  // many terms: accumulate float in double
      for (int64_t n = 0; n < batch; ++n) {
        const T* row = grad + (n * channels + c) * spatial;
        for (int64_t j = 0; j < spatial; ++j) s += row[j];
      }
      grad_bias[c] = static_cast<T>(s);
    }
  });
}

#define RAG6D_INSTANTIATE(T)                                                              \
  template void conv2d_forward<T>(const ConvGeometry&, const T*, const T*, const T*, T*); \
  template void conv2d_backward_input<T>(const ConvGeometry&, const T*, const T*, T*);    \
  template void conv2d_backward_weight<T>(const ConvGeometry&, const T*, const T*, T*);   \
  template void add_channel_bias<T>(int64_t, int64_t, int64_t, const T*, T*);             \
  template void channel_bias_backward<T>(int64_t, int64_t, int64_t, const T*, T*);
RAG6D_INSTANTIATE(float)
RAG6D_INSTANTIATE(double)
#undef RAG6D_INSTANTIATE

}  // namespace rag6d
