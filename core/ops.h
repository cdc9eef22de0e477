#pragma once
// The differentiable operations. Each family lives in its own file (core/ops_<family>.cpp) with
// its kernels in core/kernels_<family>.cpp as readable forward/backward pairs. Shapes follow
// PyTorch: images are NCHW, sequences (N, L, C), attention (B, H, L, D).
// Invalid shapes or arguments throw std::invalid_argument naming the op and the shapes.
#include <functional>
#include <vector>

#include "core/tensor.h"

namespace rag6d {

// ---- elementwise (ops_elementwise.cpp); binary ops broadcast like NumPy
Tensor add(const Tensor& a, const Tensor& b);
Tensor sub(const Tensor& a, const Tensor& b);
Tensor mul(const Tensor& a, const Tensor& b);
Tensor div(const Tensor& a, const Tensor& b);
Tensor pow(const Tensor& a, const Tensor& b);
Tensor maximum(const Tensor& a, const Tensor& b);  // gradient goes to a where a >= b
Tensor add(const Tensor& a, double b);
Tensor mul(const Tensor& a, double b);
Tensor pow(const Tensor& a, double exponent);
Tensor neg(const Tensor& a);
Tensor exp(const Tensor& a);
Tensor log(const Tensor& a);
Tensor sqrt(const Tensor& a);
Tensor abs(const Tensor& a);
Tensor sin(const Tensor& a);
Tensor cos(const Tensor& a);
Tensor tanh(const Tensor& a);
Tensor sigmoid(const Tensor& a);
Tensor relu(const Tensor& a);
Tensor gelu(const Tensor& a);  // exact: x * Phi(x) with erf
Tensor softplus(const Tensor& a, double beta = 1.0, double threshold = 20.0);
Tensor clamp(const Tensor& a, double lo, double hi);

inline Tensor operator+(const Tensor& a, const Tensor& b) { return add(a, b); }
inline Tensor operator-(const Tensor& a, const Tensor& b) { return sub(a, b); }
inline Tensor operator*(const Tensor& a, const Tensor& b) { return mul(a, b); }
inline Tensor operator/(const Tensor& a, const Tensor& b) { return div(a, b); }
inline Tensor operator+(const Tensor& a, double b) { return add(a, b); }
inline Tensor operator-(const Tensor& a, double b) { return add(a, -b); }
inline Tensor operator*(const Tensor& a, double b) { return mul(a, b); }
inline Tensor operator/(const Tensor& a, double b) { return mul(a, 1.0 / b); }
inline Tensor operator*(double a, const Tensor& b) { return mul(b, a); }
inline Tensor operator-(const Tensor& a) { return neg(a); }

// ---- reductions (ops_reduce.cpp); an empty dims list reduces over all dimensions
Tensor sum(const Tensor& a, const std::vector<int64_t>& dims = {}, bool keepdim = false);
Tensor mean(const Tensor& a, const std::vector<int64_t>& dims = {}, bool keepdim = false);
Tensor amax(const Tensor& a, const std::vector<int64_t>& dims = {}, bool keepdim = false);  // ties share the gradient
Tensor logsumexp(const Tensor& a, const std::vector<int64_t>& dims, bool keepdim = false);
Tensor softmax(const Tensor& a, int64_t dim);
Tensor log_softmax(const Tensor& a, int64_t dim);

// ---- matrix products (ops_matmul.cpp)
// (..., n, k) x (..., k, m) -> (..., n, m); batch dimensions broadcast; 1-D operands are not accepted.
Tensor matmul(const Tensor& a, const Tensor& b);
Tensor bmm(const Tensor& a, const Tensor& b);  // (B, n, k) x (B, k, m)
// x (..., in) with weight (out, in) and optional bias (out): x W^T + b.
Tensor linear(const Tensor& x, const Tensor& weight, const Tensor& bias = Tensor());

// ---- convolutions (ops_conv.cpp); weights as PyTorch: (out, in/groups, kh, kw)
struct Conv2dOptions {
  int stride_h = 1, stride_w = 1, pad_h = 0, pad_w = 0, dilation_h = 1, dilation_w = 1, groups = 1;
  static Conv2dOptions square(int stride, int pad, int dilation = 1, int groups = 1) {
    return {stride, stride, pad, pad, dilation, dilation, groups};
  }
};
Tensor conv2d(const Tensor& x, const Tensor& weight, const Tensor& bias = Tensor(), const Conv2dOptions& options = {});
// x (N, C, L), weight (out, C/groups, k)
Tensor conv1d(const Tensor& x, const Tensor& weight, const Tensor& bias = Tensor(), int stride = 1, int pad = 0,
              int dilation = 1, int groups = 1);
// weight (in, out/groups, kh, kw); output size (H-1)*stride - 2*pad + dilation*(k-1) + output_padding + 1
Tensor conv_transpose2d(const Tensor& x, const Tensor& weight, const Tensor& bias = Tensor(), int stride = 1,
                        int pad = 0, int output_padding = 0, int dilation = 1, int groups = 1);

// ---- pooling (ops_pool.cpp)
Tensor max_pool2d(const Tensor& x, int kernel, int stride, int pad = 0);
Tensor avg_pool2d(const Tensor& x, int kernel, int stride, int pad = 0);  // count_include_pad = true
Tensor adaptive_avg_pool2d(const Tensor& x, int out_h, int out_w);

// ---- resampling (ops_resample.cpp)
// Source positions follow PyTorch. A positive scale_h / scale_w is PyTorch's scale_factor passed
// through (recompute_scale_factor = False): without align_corners the source step is then
// 1 / scale instead of in / out, as DINOv2's position-embedding interpolation relies on.
Tensor interpolate_bilinear(const Tensor& x, int out_h, int out_w, bool align_corners, double scale_h = 0,
                            double scale_w = 0);
Tensor interpolate_bicubic(const Tensor& x, int out_h, int out_w, bool align_corners, double scale_h = 0,
                           double scale_w = 0);  // A = -0.75
// x (N, C, H, W), grid (N, Ho, Wo, 2) in [-1, 1] (x then y); zero padding outside.
Tensor grid_sample(const Tensor& x, const Tensor& grid, bool align_corners);

// ---- normalisation (ops_norm.cpp)
// Normalises over the last dimension; weight and bias (C) are optional.
Tensor layer_norm(const Tensor& x, const Tensor& weight, const Tensor& bias, double eps = 1e-5);
// x (N, C, ...). In training mode uses batch statistics and updates the running buffers in place
// (momentum, unbiased variance) when they are given; in eval mode uses the running statistics.
Tensor batch_norm(const Tensor& x, Tensor running_mean, Tensor running_var, const Tensor& weight, const Tensor& bias,
                  bool training, double momentum = 0.1, double eps = 1e-5);
// Training-mode batch norm over a batch split across processes. all_sum(values, n) sums n doubles in
// place over the processes (train/process_group.h): the statistics, the running-buffer update and the
// mean terms of the input gradient are those of the whole batch; the weight and bias gradients are
// this process's parts (summed over the processes with the other gradients). Every process must
// make the same calls in the same order, forward and backward.
using AllSum = std::function<void(double* values, int64_t n)>;
Tensor sync_batch_norm(const Tensor& x, Tensor running_mean, Tensor running_var, const Tensor& weight,
                       const Tensor& bias, const AllSum& all_sum, double momentum = 0.1, double eps = 1e-5);
Tensor group_norm(const Tensor& x, int groups, const Tensor& weight, const Tensor& bias, double eps = 1e-5);

// ---- attention (ops_attention.cpp)
// q (B, H, Lq, D), k and v (B, H, Lk, D) -> (B, H, Lq, D); softmax(q k^T * scale) v, computed
// blockwise with an online softmax; scale <= 0 means 1/sqrt(D).
Tensor scaled_dot_product_attention(const Tensor& q, const Tensor& k, const Tensor& v, double scale = 0);

// ---- shape (ops_shape.cpp)
Tensor cat(const std::vector<Tensor>& tensors, int64_t dim);
Tensor stack(const std::vector<Tensor>& tensors, int64_t dim);
std::vector<Tensor> split(const Tensor& x, const std::vector<int64_t>& sizes, int64_t dim);
std::vector<Tensor> chunk(const Tensor& x, int64_t chunks, int64_t dim);

// ---- indexing (ops_index.cpp); indices are int64 values stored in a tensor of any dtype
Tensor index_select(const Tensor& x, int64_t dim, const std::vector<int64_t>& index);
// out[i][j] = x[i][index[i][j]] along dim (index has x's rank).
Tensor gather(const Tensor& x, int64_t dim, const std::vector<int64_t>& index, const Shape& index_shape);
// out = zeros(shape); out[index[i]] += src[i] along dim 0 (rows).
Tensor scatter_add_rows(const Tensor& src, const std::vector<int64_t>& index, int64_t rows);

// ---- losses (ops_loss.cpp); reductions are means over the batch
// logits (N, C), target class per row.
Tensor cross_entropy(const Tensor& logits, const std::vector<int64_t>& target);
// InfoNCE: cross_entropy of the rows [positive[i], negatives[i, :]] with class 0, without building
// them: positive (N), negatives (N, M).
Tensor infonce_cross_entropy(const Tensor& positive, const Tensor& negatives);
Tensor l1_loss(const Tensor& prediction, const Tensor& target);
Tensor bce_with_logits(const Tensor& logits, const Tensor& target);
// Inverted dropout: zeroes with probability p and scales by 1/(1-p); identity when !training.
Tensor dropout(const Tensor& x, double p, bool training, class Generator& gen);

}  // namespace rag6d
