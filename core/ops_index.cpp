// Indexing: index_select and scatter_add_rows are each other's backward (select rows / add rows
// back), gather's backward scatters into a zero tensor. Every index is bounds-checked up front.
#include <algorithm>
#include <stdexcept>
#include <string>

#include "core/autograd.h"
#include "core/ops.h"
#include "core/parallel.h"
#include "core/strided.h"

namespace rag6d {

namespace {

using Grads = std::vector<Tensor>;

void check_indices(const char* op, const std::vector<int64_t>& index, int64_t size, int64_t dim, const Shape& shape) {
  for (size_t i = 0; i < index.size(); ++i)
    if (index[i] < 0 || index[i] >= size)
      throw std::out_of_range(std::string(op) + ": index " + std::to_string(index[i]) + " at position " +
                              std::to_string(i) + " is out of range for dimension " + std::to_string(dim) +
                              " of size " + std::to_string(size) + " of " + shape_str(shape));
}

// A contiguous tensor seen as (outer, rows, inner): "rows" is the indexed dimension.
struct RowLayout {
  int64_t outer = 1, rows = 1, inner = 1;
};

RowLayout row_layout(const Shape& shape, int64_t dim) {
  RowLayout l;
  for (int64_t d = 0; d < static_cast<int64_t>(shape.size()); ++d) {
    if (d < dim) l.outer *= shape[d];
    if (d > dim) l.inner *= shape[d];
  }
  l.rows = shape.empty() ? 1 : shape[dim];
  return l;
}

// out (outer, n, inner) = x (outer, rows, inner) at rows index[0..n).
template <class T>
void select_rows(T* out, const T* x, const std::vector<int64_t>& index, RowLayout l) {
  const int64_t n = static_cast<int64_t>(index.size());
  parallel_for(l.outer * n, l.inner, [&](int64_t begin, int64_t end) {
    for (int64_t on = begin; on < end; ++on) {
      const int64_t o = on / n, i = on % n;
      const T* src = x + (o * l.rows + index[i]) * l.inner;
      T* dst = out + on * l.inner;
      for (int64_t j = 0; j < l.inner; ++j) dst[j] = src[j];
    }
  });
}

// out (outer, rows, inner) = 0, then out[:, index[i], :] += src[:, i, :]. Repeated indices add up,
// so only the outer dimension is split between threads.
template <class T>
void scatter_add_rows_kernel(T* out, const T* src, const std::vector<int64_t>& index, RowLayout l) {
  const int64_t n = static_cast<int64_t>(index.size());
  std::fill(out, out + l.outer * l.rows * l.inner, T(0));
  parallel_for(l.outer, n * l.inner, [&](int64_t begin, int64_t end) {
    for (int64_t o = begin; o < end; ++o)
      for (int64_t i = 0; i < n; ++i) {
        const T* s = src + (o * n + i) * l.inner;
        T* d = out + (o * l.rows + index[i]) * l.inner;
        for (int64_t j = 0; j < l.inner; ++j) d[j] += s[j];
      }
  });
}

Tensor select_rows_of(const Tensor& x, int64_t dim, const std::vector<int64_t>& index) {
  const Tensor xc = x.detach().contiguous();
  Shape shape = x.shape();
  shape[dim] = static_cast<int64_t>(index.size());
  Tensor out = Tensor::empty(shape, x.dtype());
  dispatch(x.dtype(), [&](auto zero) {
    using T = decltype(zero);
    select_rows<T>(out.data<T>(), xc.data<T>(), index, row_layout(x.shape(), dim));
  });
  return out;
}

Tensor scatter_rows_of(const Tensor& src, int64_t dim, const std::vector<int64_t>& index, int64_t rows) {
  const Tensor sc = src.detach().contiguous();
  Shape shape = src.shape();
  shape[dim] = rows;
  Tensor out = Tensor::empty(shape, src.dtype());
  dispatch(src.dtype(), [&](auto zero) {
    using T = decltype(zero);
    scatter_add_rows_kernel<T>(out.data<T>(), sc.data<T>(), index, row_layout(shape, dim));
  });
  return out;
}

// Calls f(x_offset, flat_position) for every element of an index of shape index_shape: the
// offset of x[i0, .., index[flat], .., ik] with index[flat] along dim.
template <class F>
void for_each_gathered(const Tensor& x, int64_t dim, const std::vector<int64_t>& index, const Shape& index_shape,
                       F&& f) {
  Shape strides = x.strides();
  const int64_t dim_stride = strides[dim];
  strides[dim] = 0;
  int64_t flat = 0;
  for_each_offsets<1>(index_shape, {&strides}, {x.offset()}, [&](int64_t base) {
    f(base + index[flat] * dim_stride, flat);
    ++flat;
  });
}

}  // namespace

Tensor index_select(const Tensor& x, int64_t dim, const std::vector<int64_t>& index) {
  if (x.dim() == 0) throw std::invalid_argument("index_select: input must have at least one dimension");
  dim = wrap_dim(dim, x.dim(), "index_select");
  check_indices("index_select", index, x.size(dim), dim, x.shape());
  Tensor out = select_rows_of(x, dim, index);
  const int64_t rows = x.size(dim);
  return record("index_select", out, {x}, [=](const Tensor& g) { return Grads{scatter_rows_of(g, dim, index, rows)}; });
}

Tensor scatter_add_rows(const Tensor& src, const std::vector<int64_t>& index, int64_t rows) {
  if (src.dim() == 0 || src.size(0) != static_cast<int64_t>(index.size()))
    throw std::invalid_argument("scatter_add_rows: src " + shape_str(src.shape()) + " needs one row per index (" +
                                std::to_string(index.size()) + " indices)");
  if (rows < 0) throw std::invalid_argument("scatter_add_rows: negative row count " + std::to_string(rows));
  Shape out_shape = src.shape();
  out_shape[0] = rows;
  check_indices("scatter_add_rows", index, rows, 0, out_shape);
  Tensor out = scatter_rows_of(src, 0, index, rows);
  return record("scatter_add_rows", out, {src}, [=](const Tensor& g) { return Grads{select_rows_of(g, 0, index)}; });
}

Tensor gather(const Tensor& x, int64_t dim, const std::vector<int64_t>& index, const Shape& index_shape) {
  dim = wrap_dim(dim, x.dim(), "gather");
  if (static_cast<int64_t>(index_shape.size()) != x.dim() ||
      shape_numel(index_shape) != static_cast<int64_t>(index.size()))
    throw std::invalid_argument("gather: index of shape " + shape_str(index_shape) + " with " +
                                std::to_string(index.size()) + " values does not fit input " + shape_str(x.shape()) +
                                " (same rank, one value per element)");
  for (int64_t d = 0; d < x.dim(); ++d)
    if (d != dim && index_shape[d] > x.size(d))
      throw std::invalid_argument("gather: index shape " + shape_str(index_shape) + " exceeds input " +
                                  shape_str(x.shape()) + " in dimension " + std::to_string(d));
  check_indices("gather", index, x.size(dim), dim, x.shape());
  Tensor out = Tensor::empty(index_shape, x.dtype());
  dispatch(x.dtype(), [&](auto zero) {
    using T = decltype(zero);
    const T* px = static_cast<const T*>(x.storage()->data);
    T* po = out.data<T>();
    for_each_gathered(x, dim, index, index_shape, [&](int64_t offset, int64_t i) { po[i] = px[offset]; });
  });
  const Shape x_shape = x.shape();
  return record("gather", out, {x}, [=](const Tensor& g) {
    const Tensor gc = g.contiguous();
    Tensor dx = zeros(x_shape, g.dtype());
    dispatch(g.dtype(), [&](auto zero) {
      using T = decltype(zero);
      const T* pg = gc.data<T>();
      T* pd = dx.data<T>();
      for_each_gathered(dx, dim, index, index_shape, [&](int64_t offset, int64_t i) { pd[offset] += pg[i]; });
    });
    return Grads{dx};
  });
}

}  // namespace rag6d
