#pragma once
// Internal: elementwise maps over one or two (broadcast) tensors into a new contiguous tensor.
// Contiguous same-shape operands take a flat, parallel loop (core/parallel.h); others iterate strides.
#include <stdexcept>
#include <string>

#include "core/autograd.h"
#include "core/parallel.h"
#include "core/strided.h"

namespace rag6d {

Shape broadcast_shapes(const Shape& a, const Shape& b, const char* op);

inline void require_same_dtype(const Tensor& a, const Tensor& b, const char* op) {
  if (a.dtype() != b.dtype())
    throw std::invalid_argument(std::string(op) + ": dtypes differ (" + dtype_name(a.dtype()) + " and " +
                                dtype_name(b.dtype()) + ")");
}

// out[i] = f(a[i]) with f generic over the element type.
template <class F>
Tensor map_unary(const Tensor& a, F&& f) {
  Tensor out = Tensor::empty(a.shape(), a.dtype());
  dispatch(a.dtype(), [&](auto zero) {
    using T = decltype(zero);
    T* o = out.data<T>();
    if (a.is_contiguous()) {
      const T* x = a.data<T>();
      const int64_t n = a.numel();
      parallel_for(n, 1, [&](int64_t begin, int64_t end) {
        for (int64_t i = begin; i < end; ++i) o[i] = f(x[i]);
      });
    } else {
      const T* base = static_cast<const T*>(a.storage()->data);
      int64_t i = 0;
      for_each_offset(a, [&](int64_t off) { o[i++] = f(base[off]); });
    }
  });
  return out;
}

// out[i] = f(a[i], b[i]) after broadcasting a and b to a common shape.
template <class F>
Tensor map_binary(const Tensor& a, const Tensor& b, const char* op, F&& f) {
  require_same_dtype(a, b, op);
  const Shape shape = broadcast_shapes(a.shape(), b.shape(), op);
  Tensor out = Tensor::empty(shape, a.dtype());
  dispatch(a.dtype(), [&](auto zero) {
    using T = decltype(zero);
    T* o = out.data<T>();
    if (a.shape() == shape && b.shape() == shape && a.is_contiguous() && b.is_contiguous()) {
      const T* x = a.data<T>();
      const T* y = b.data<T>();
      const int64_t n = out.numel();
      parallel_for(n, 1, [&](int64_t begin, int64_t end) {
        for (int64_t i = begin; i < end; ++i) o[i] = f(x[i], y[i]);
      });
    } else {
      NoGradGuard no_grad;  // the expanded views are internal
      const Tensor ea = a.expand(shape), eb = b.expand(shape);
      const T* xa = static_cast<const T*>(ea.storage()->data);
      const T* xb = static_cast<const T*>(eb.storage()->data);
      int64_t i = 0;
      for_each_offset2(ea, eb, [&](int64_t oa, int64_t ob) { o[i++] = f(xa[oa], xb[ob]); });
    }
  });
  return out;
}

}  // namespace rag6d
