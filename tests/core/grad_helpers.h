#pragma once
// Shared helpers of the gradient-check tests.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "core/gradcheck.h"
#include "core/ops.h"
#include "core/parallel.h"
#include "core/random.h"

namespace rag6d::test {

// Runs body once single-threaded and once with two threads (the kernels' serial and threaded paths).
template <class Body>
void with_one_and_two_threads(Body&& body) {
  const int saved = num_threads();
  for (int threads : {1, 2}) {
    INFO("threads " << threads);
    set_num_threads(threads);
    body();
  }
  set_num_threads(saved);
}

// A float64 leaf requiring grad, filled with N(0, 1) (or U[lo, hi) when lo < hi).
inline Tensor leaf(const Shape& shape, uint64_t seed, double lo = 0, double hi = 0) {
  Generator gen(seed);
  Tensor t = lo < hi ? rand(shape, gen, DType::F64) : randn(shape, gen, DType::F64);
  if (lo < hi) t = (t * (hi - lo) + lo).detach();
  t.requires_grad_();
  return t;
}

inline Tensor constant(const Shape& shape, uint64_t seed) {
  Generator gen(seed);
  return randn(shape, gen, DType::F64);
}

// max |a - b| over all elements (same shapes).
inline double max_diff(const Tensor& a, const Tensor& b) {
  REQUIRE(a.shape() == b.shape());
  const std::vector<double> x = a.to_doubles(), y = b.to_doubles();
  double m = 0;
  for (size_t i = 0; i < x.size(); ++i) m = std::max(m, std::abs(x[i] - y[i]));
  return m;
}

}  // namespace rag6d::test

#define CHECK_GRADS(fn, ...)                                \
  do {                                                      \
    const auto result_ = rag6d::gradcheck(fn, __VA_ARGS__); \
    INFO(result_.message);                                  \
    CHECK(result_.ok);                                      \
  } while (0)
