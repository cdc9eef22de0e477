#pragma once
// Internal helpers for kernels: dtype dispatch and iteration over strided tensors in row-major
// logical order. The innermost dimension is a plain loop so that contiguous data vectorises.
#include <array>
#include <tuple>
#include <vector>

#include "core/tensor.h"

namespace rag6d {

// Calls f(float{}) or f(double{}) for the tensor's dtype; the argument's type is the element type.
template <class F>
void dispatch(DType dtype, F&& f) {
  if (dtype == DType::F32)
    f(float{});
  else
    f(double{});
}

// Calls f(offset_a, offset_b, ...) for every index of `shape`, with offsets (in elements) into each
// operand computed from its strides (a stride of 0 broadcasts).
template <size_t K, class F>
void for_each_offsets(const Shape& shape, const std::array<const Shape*, K>& strides,
                      const std::array<int64_t, K>& base, F&& f) {
  const size_t rank = shape.size();
  for (int64_t s : shape)
    if (s == 0) return;
  if (rank == 0) {
    std::apply(f, base);
    return;
  }
  std::vector<int64_t> index(rank, 0);
  std::array<int64_t, K> offset = base;
  const int64_t inner = shape[rank - 1];
  std::array<int64_t, K> inner_stride;
  for (size_t k = 0; k < K; ++k) inner_stride[k] = (*strides[k])[rank - 1];
  while (true) {
    std::array<int64_t, K> o = offset;
    for (int64_t i = 0; i < inner; ++i) {
      std::apply(f, o);
      for (size_t k = 0; k < K; ++k) o[k] += inner_stride[k];
    }
    // Advance the outer index (odometer), updating offsets incrementally.
    size_t d = rank - 1;
    while (true) {
      if (d == 0) return;
      --d;
      ++index[d];
      for (size_t k = 0; k < K; ++k) offset[k] += (*strides[k])[d];
      if (index[d] < shape[d]) break;
      for (size_t k = 0; k < K; ++k) offset[k] -= (*strides[k])[d] * shape[d];
      index[d] = 0;
    }
  }
}

template <class F>
void for_each_offset(const Tensor& t, F&& f) {
  for_each_offsets<1>(t.shape(), {&t.strides()}, {t.offset()}, [&](int64_t o) { f(o); });
}

// a and b must have the same shape.
template <class F>
void for_each_offset2(const Tensor& a, const Tensor& b, F&& f) {
  for_each_offsets<2>(a.shape(), {&a.strides(), &b.strides()}, {a.offset(), b.offset()},
                      [&](int64_t oa, int64_t ob) { f(oa, ob); });
}

}  // namespace rag6d
