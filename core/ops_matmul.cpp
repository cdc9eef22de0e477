// Matrix products through core/gemm. Transposed views are passed to GEMM as transposed operands
// rather than copied; batch dimensions broadcast; a batched x 2-D product is folded into one GEMM.
#include <algorithm>
#include <stdexcept>

#include "core/autograd.h"
#include "core/elementwise_map.h"
#include "core/gemm.h"
#include "core/ops.h"
#include "core/parallel.h"

namespace rag6d {

namespace {

using Grads = std::vector<Tensor>;

// The last two dimensions of t as a GEMM operand: row-major (trans = false) or the transpose of a
// row-major matrix (trans = true), with leading dimension ld. Other layouts are copied.
struct MatrixOperand {
  Tensor t;
  bool trans = false;
  int64_t ld = 0;
};

MatrixOperand matrix_operand(const Tensor& x) {
  const int64_t rows = x.size(-2), cols = x.size(-1);
  const int64_t rs = x.strides()[x.dim() - 2], cs = x.strides()[x.dim() - 1];
  if ((cs == 1 || cols == 1) && (rs >= cols || rows == 1)) return {x, false, std::max<int64_t>({rs, cols, 1})};
  if ((rs == 1 || rows == 1) && (cs >= rows || cols == 1)) return {x, true, std::max<int64_t>({cs, rows, 1})};
  const Tensor c = x.contiguous();
  return {c, false, std::max<int64_t>(cols, 1)};
}

void check_matmul(const Tensor& a, const Tensor& b, const char* op) {
  if (a.dim() < 2 || b.dim() < 2)
    throw std::invalid_argument(std::string(op) + ": operands need at least 2 dimensions, got " + shape_str(a.shape()) +
                                " and " + shape_str(b.shape()));
  if (a.size(-1) != b.size(-2))
    throw std::invalid_argument(std::string(op) + ": inner sizes differ in " + shape_str(a.shape()) + " x " +
                                shape_str(b.shape()));
  require_same_dtype(a, b, op);
}

// Batch offsets (in elements) of every matrix of t expanded to batch_shape.
std::vector<int64_t> batch_offsets(const Tensor& t, const Shape& batch_shape) {
  Shape full = batch_shape;
  full.push_back(t.size(-2));
  full.push_back(t.size(-1));
  const Tensor e = t.expand(full);
  std::vector<int64_t> offsets;
  offsets.reserve(shape_numel(batch_shape));
  Shape strides(e.strides().begin(), e.strides().end() - 2);
  if (batch_shape.empty()) return {e.offset()};
  for_each_offsets<1>(batch_shape, {&strides}, {e.offset()}, [&](int64_t o) { offsets.push_back(o); });
  return offsets;
}

Tensor matmul_forward(const Tensor& a, const Tensor& b) {
  NoGradGuard no_grad;
  const int64_t n = a.size(-2), k = a.size(-1), m = b.size(-1);
  // Batched (or 2-D) times 2-D with a contiguous left operand: one GEMM over all rows.
  if (b.dim() == 2 && a.dim() > 2 && a.is_contiguous()) {
    Shape out_shape = a.shape();
    out_shape.back() = m;
    return matmul_forward(a.reshape({-1, k}), b).reshape(out_shape);
  }
  const Shape batch = broadcast_shapes(Shape(a.shape().begin(), a.shape().end() - 2),
                                       Shape(b.shape().begin(), b.shape().end() - 2), "matmul");
  const MatrixOperand A = matrix_operand(a), B = matrix_operand(b);
  const std::vector<int64_t> oa = batch_offsets(A.t, batch), ob = batch_offsets(B.t, batch);
  Shape out_shape = batch;
  out_shape.push_back(n);
  out_shape.push_back(m);
  Tensor out = Tensor::empty(out_shape, a.dtype());
  const int64_t count = static_cast<int64_t>(oa.size());
  dispatch(a.dtype(), [&](auto zero) {
    using T = decltype(zero);
    const T* pa = static_cast<const T*>(A.t.storage()->data);
    const T* pb = static_cast<const T*>(B.t.storage()->data);
    T* po = out.data<T>();
    // Many small products: spread over the threads. Few large ones: let each GEMM use them all.
    const bool spread = count >= 2 * num_threads() || n * m * k < (1 << 18);
    parallel_for(count, spread ? n * m * k : 0, [&](int64_t begin, int64_t end) {
      for (int64_t i = begin; i < end; ++i)
        gemm<T>(A.trans, B.trans, n, m, k, T(1), pa + oa[i], A.ld, pb + ob[i], B.ld, T(0), po + i * n * m, m);
    });
  });
  return out;
}

}  // namespace

Tensor matmul(const Tensor& a, const Tensor& b) {
  check_matmul(a, b, "matmul");
  Tensor out = matmul_forward(a, b);
  if (!needs_grad({&a, &b})) return out;
  SavedTensor sa(a), sb(b);
  const bool ga = a.requires_grad(), gb = b.requires_grad();
  return record("matmul", out, {a, b}, [=](const Tensor& g) {
    const Tensor &av = sa.get("matmul"), &bv = sb.get("matmul");
    Tensor grad_a = ga ? matmul(g, bv.transpose(-1, -2)) : Tensor();
    Tensor grad_b;
    if (gb) {
      if (bv.dim() == 2 && av.dim() > 2)  // fold the batch: one GEMM instead of a batch and a sum
        grad_b = matmul(av.reshape({-1, av.size(-1)}).transpose(0, 1), g.reshape({-1, g.size(-1)}));
      else
        grad_b = matmul(av.transpose(-1, -2), g);
    }
    return Grads{grad_a, grad_b};
  });
}

Tensor bmm(const Tensor& a, const Tensor& b) {
  if (a.dim() != 3 || b.dim() != 3 || a.size(0) != b.size(0))
    throw std::invalid_argument("bmm: expected (B, n, k) and (B, k, m), got " + shape_str(a.shape()) + " and " +
                                shape_str(b.shape()));
  return matmul(a, b);
}

namespace {

// y (rows, out) = x (rows, in) W^T + b in one GEMM, which adds b as it stores y.
Tensor linear_forward(const Tensor& x, const Tensor& weight, const Tensor& bias) {
  NoGradGuard no_grad;
  const int64_t in = x.size(-1), out_features = weight.size(0), rows = x.numel() / std::max<int64_t>(in, 1);
  Shape out_shape = x.shape();
  out_shape.back() = out_features;
  Tensor out = Tensor::empty(out_shape, x.dtype());
  const MatrixOperand W = matrix_operand(weight.transpose(0, 1));
  const Tensor b = bias.contiguous();
  dispatch(x.dtype(), [&](auto zero) {
    using T = decltype(zero);
    gemm<T>(false, W.trans, rows, out_features, in, T(1), x.data<T>(), in, W.t.data<T>(), W.ld, T(0), out.data<T>(),
            out_features, GemmBias<T>{nullptr, b.data<T>()});
  });
  return out;
}

}  // namespace

Tensor linear(const Tensor& x, const Tensor& weight, const Tensor& bias) {
  if (weight.dim() != 2 || x.dim() < 1 || x.size(-1) != weight.size(1))
    throw std::invalid_argument("linear: input " + shape_str(x.shape()) + " does not match weight " +
                                shape_str(weight.shape()) + " (out, in)");
  if (bias.defined() && (bias.dim() != 1 || bias.size(0) != weight.size(0)))
    throw std::invalid_argument("linear: bias " + shape_str(bias.shape()) + " does not match weight " +
                                shape_str(weight.shape()));
  Tensor x2 = x.dim() == 1 ? x.unsqueeze(0) : x;
  if (!bias.defined() || !x2.is_contiguous()) {
    Tensor y = matmul(x2, weight.transpose(0, 1));
    if (bias.defined()) y = add(y, bias);
    return x.dim() == 1 ? y.squeeze(0) : y;
  }
  require_same_dtype(x2, weight, "linear");
  require_same_dtype(x2, bias, "linear");
  Tensor y = linear_forward(x2, weight, bias);
  if (needs_grad({&x2, &weight, &bias})) {
    SavedTensor sx(x2), sw(weight);
    const bool gx = x2.requires_grad(), gw = weight.requires_grad();
    y = record("linear", y, {x2, weight, bias}, [=](const Tensor& g) {
      const Tensor &xv = sx.get("linear"), &wv = sw.get("linear");
      Tensor grad_x = gx ? matmul(g, wv) : Tensor();
      Tensor grad_w =
          gw ? matmul(g.reshape({-1, g.size(-1)}).transpose(0, 1), xv.reshape({-1, xv.size(-1)})) : Tensor();
      return Grads{grad_x, grad_w, g};  // the bias gradient: g summed to (out) by the engine
    });
  }
  return x.dim() == 1 ? y.squeeze(0) : y;
}

}  // namespace rag6d
