// Reductions over dimensions, softmax and log-softmax. The reduced dimensions are moved last and
// made contiguous, so every kernel is a loop over rows of length R.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/autograd.h"
#include "core/elementwise_map.h"
#include "core/lane_sum.h"
#include "core/ops.h"
#include "core/parallel.h"

namespace rag6d {

namespace {

using Grads = std::vector<Tensor>;

struct Reduction {
  Tensor rows;           // contiguous (outer, R) view of the input, reduced dims last (see `leading`)
  bool leading = false;  // the reduced dims lead a contiguous input: rows is the input, (R, outer)
  int64_t outer = 1;     // number of rows
  int64_t length = 1;    // R
  Shape keep_shape;      // output shape with reduced dims kept as 1
  Shape out_shape;       // output shape as requested (keepdim or not)
};

// With keep_leading, reduced dims that lead a contiguous input (a bias gradient (N, C) -> (C)) are
// left in place rather than transposed last by a copy of the whole input.
Reduction prepare(const Tensor& a, std::vector<int64_t> dims, bool keepdim, const char* op, bool keep_leading = false) {
  const int64_t rank = a.dim();
  if (dims.empty()) {
    dims.resize(rank);
    std::iota(dims.begin(), dims.end(), 0);
  }
  std::vector<bool> reduced(rank, false);
  for (int64_t& d : dims) {
    d = wrap_dim(d, rank, op);
    if (reduced[d]) throw std::invalid_argument(std::string(op) + ": dimension " + std::to_string(d) + " repeated");
    reduced[d] = true;
  }
  Reduction r;
  std::vector<int64_t> order;
  for (int64_t d = 0; d < rank; ++d)
    if (!reduced[d]) {
      order.push_back(d);
      r.outer *= a.shape()[d];
    }
  for (int64_t d = 0; d < rank; ++d)
    if (reduced[d]) {
      order.push_back(d);
      r.length *= a.shape()[d];
    }
  r.keep_shape = a.shape();
  for (int64_t d = 0; d < rank; ++d)
    if (reduced[d]) r.keep_shape[d] = 1;
  for (int64_t d = 0; d < rank; ++d)
    if (!reduced[d] || keepdim) r.out_shape.push_back(r.keep_shape[d]);
  NoGradGuard no_grad;
  const int64_t reduced_count = std::count(reduced.begin(), reduced.end(), true);
  r.leading = keep_leading && a.is_contiguous() && reduced_count < rank &&
              std::all_of(reduced.begin(), reduced.begin() + reduced_count, [](bool b) { return b; });
  r.rows = r.leading ? a : a.permute(order).contiguous();
  return r;
}

// Applies row(const T* x, R) -> T to every row.
template <class RowFn>
Tensor reduce_rows(const Reduction& r, RowFn&& row) {
  Tensor out = Tensor::empty(r.out_shape, r.rows.dtype());
  dispatch(r.rows.dtype(), [&](auto zero) {
    using T = decltype(zero);
    const T* x = r.rows.data<T>();
    T* o = out.data<T>();
    const int64_t outer = r.outer, len = r.length;
    parallel_for(outer, len, [&](int64_t begin, int64_t end) {
      for (int64_t i = begin; i < end; ++i) o[i] = row(x + i * len, len);
    });
  });
  return out;
}

// The sum over the R leading rows of a (R, outer) input: rows are added one after another into the
// output, a loop over contiguous columns that vectorises; threads take disjoint column blocks.
Tensor sum_leading_rows(const Reduction& r) {
  Tensor out = Tensor::empty(r.out_shape, r.rows.dtype());
  dispatch(r.rows.dtype(), [&](auto zero) {
    using T = decltype(zero);
    const T* x = r.rows.data<T>();
    T* o = out.data<T>();
    const int64_t rows = r.length, cols = r.outer;
    parallel_for(cols, rows, [&](int64_t begin, int64_t end) {
      std::fill(o + begin, o + end, T(0));
      for (int64_t i = 0; i < rows; ++i) {
        const T* xi = x + i * cols;
        for (int64_t j = begin; j < end; ++j) o[j] += xi[j];
      }
    });
  });
  return out;
}

// Broadcasts a reduced tensor (any keepdim) back to the input's shape.
Tensor expand_back(const Tensor& reduced, const Shape& keep_shape, const Shape& in_shape) {
  return reduced.reshape(keep_shape).expand(in_shape);
}

}  // namespace

Tensor sum(const Tensor& a, const std::vector<int64_t>& dims, bool keepdim) {
  Reduction r = prepare(a, dims, keepdim, "sum", /*keep_leading=*/true);
  Tensor out = r.leading ? sum_leading_rows(r) : reduce_rows(r, [](const auto* x, int64_t n) {
    using T = std::remove_const_t<std::remove_pointer_t<decltype(x)>>;
    return lane_sum<T>(n, [x](int64_t j) { return x[j]; });
  });
  const Shape keep = r.keep_shape, in = a.shape();
  return record("sum", out, {a}, [keep, in](const Tensor& g) { return Grads{expand_back(g, keep, in)}; });
}

Tensor mean(const Tensor& a, const std::vector<int64_t>& dims, bool keepdim) {
  Reduction r = prepare(a, dims, keepdim, "mean");
  const double scale = r.length ? 1.0 / r.length : std::numeric_limits<double>::quiet_NaN();
  return mul(sum(a, dims, keepdim), scale);
}

Tensor amax(const Tensor& a, const std::vector<int64_t>& dims, bool keepdim) {
  Reduction r = prepare(a, dims, keepdim, "amax");
  if (r.length == 0) throw std::invalid_argument("amax: reduction over an empty dimension of " + shape_str(a.shape()));
  Tensor out = reduce_rows(r, [](const auto* x, int64_t n) { return *std::max_element(x, x + n); });
  if (!needs_grad({&a})) return out;
  SavedTensor sa(a), so(out);
  const Shape keep = r.keep_shape, in = a.shape();
  return record("amax", out, {a}, [=](const Tensor& g) {
    // Ties share the gradient equally, as PyTorch's amax does.
    Tensor is_max = map_binary(sa.get("amax"), expand_back(so.get("amax"), keep, in), "amax",
                               [](auto x, auto m) { return decltype(x)(x == m ? 1 : 0); });
    Tensor count = sum_to_shape(is_max, keep);
    return Grads{mul(is_max, div(expand_back(g, keep, in), count))};
  });
}

Tensor logsumexp(const Tensor& a, const std::vector<int64_t>& dims, bool keepdim) {
  Reduction r = prepare(a, dims, keepdim, "logsumexp");
  Tensor out = reduce_rows(r, [](const auto* x, int64_t n) {
    using T = std::remove_const_t<std::remove_pointer_t<decltype(x)>>;
    if (n == 0) return -std::numeric_limits<T>::infinity();
    const T m = *std::max_element(x, x + n);
    if (!std::isfinite(m)) return m;
    T s = 0;
    for (int64_t j = 0; j < n; ++j) s += std::exp(x[j] - m);
    return m + std::log(s);
  });
  if (!needs_grad({&a})) return out;
  SavedTensor sa(a), so(out);
  const Shape keep = r.keep_shape, in = a.shape();
  return record("logsumexp", out, {a}, [=](const Tensor& g) {
    Tensor p = exp(sub(sa.get("logsumexp"), expand_back(so.get("logsumexp"), keep, in)));
    return Grads{mul(p, expand_back(g, keep, in))};
  });
}

namespace {

// Softmax or log-softmax along the last dimension of a contiguous tensor, rows of length n:
// y = x - m - log(sum exp(x - m)) with m the row maximum, so large inputs lose no precision.
template <class T>
void softmax_rows(const T* x, T* y, int64_t rows, int64_t n, bool log_output) {
  parallel_for(rows, 8 * n, [&](int64_t begin, int64_t end) {  // exp: several times a copy
    for (int64_t r = begin; r < end; ++r) {
      const T* xr = x + r * n;
      T* yr = y + r * n;
      const T m = n ? *std::max_element(xr, xr + n) : T(0);
      T s = 0;
      for (int64_t j = 0; j < n; ++j) s += std::exp(xr[j] - m);
      if (log_output) {
        const T log_s = std::log(s);
        for (int64_t j = 0; j < n; ++j) yr[j] = xr[j] - m - log_s;
      } else {
        const T inv = 1 / s;
        for (int64_t j = 0; j < n; ++j) yr[j] = std::exp(xr[j] - m) * inv;
      }
    }
  });
}

Tensor softmax_impl(const Tensor& a, int64_t dim, bool log_output) {
  dim = wrap_dim(dim, a.dim(), log_output ? "log_softmax" : "softmax");
  const int64_t last = a.dim() - 1;
  Tensor rows;
  {
    NoGradGuard no_grad;
    rows = a.transpose(dim, last).contiguous();
  }
  Tensor y = Tensor::empty(rows.shape(), a.dtype());
  const int64_t n = a.dim() ? a.shape()[dim] : 1;
  dispatch(a.dtype(), [&](auto zero) {
    using T = decltype(zero);
    softmax_rows<T>(rows.data<T>(), y.data<T>(), n ? rows.numel() / n : 0, n, log_output);
  });
  Tensor out = a.dim() ? y.transpose(dim, last) : y;  // a view back in the input's layout
  if (!needs_grad({&a})) return out;
  SavedTensor so(out);
  const char* name = log_output ? "log_softmax" : "softmax";
  return record(name, out, {a}, [=](const Tensor& g) {
    const Tensor& yv = so.get(name);
    if (log_output)  // g - softmax * sum(g)
      return Grads{sub(g, mul(exp(yv), sum(g, {dim}, true)))};
    return Grads{mul(yv, sub(g, sum(mul(g, yv), {dim}, true)))};  // y (g - sum(g y))
  });
}

}  // namespace

Tensor log_softmax(const Tensor& a, int64_t dim) { return softmax_impl(a, dim, true); }
Tensor softmax(const Tensor& a, int64_t dim) { return softmax_impl(a, dim, false); }

}  // namespace rag6d
