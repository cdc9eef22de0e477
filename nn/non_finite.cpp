#include "nn/non_finite.h"

#include <cmath>

#include "core/lane_sum.h"

namespace rag6d::nn {

namespace {
// x * 0 is 0 for a finite x and NaN for inf or NaN, so the sum is NaN exactly when a value is not
// finite: a loop without an early exit, which vectorises (an isfinite test per value ran every
// training step over every gradient, 3% of a step).
template <typename T>
bool all_finite(const T* v, int64_t n) {
  return std::isfinite(lane_sum<T>(n, [v](int64_t i) { return v[i] * T(0); }));
}
}  // namespace

bool all_finite(const Tensor& t) {
  const Tensor c = t.contiguous();
  return c.dtype() == DType::F32 ? all_finite(c.data<float>(), c.numel()) : all_finite(c.data<double>(), c.numel());
}

std::string first_non_finite_gradient(const Module& module) {
  for (const auto& [name, p] : module.named_parameters())
    if (p.grad().defined() && !all_finite(p.grad())) return name;
  return "";
}

std::string first_non_finite_parameter(const Module& module) {
  for (const auto& [name, p] : module.named_parameters())
    if (!all_finite(p)) return name;
  return "";
}

}  // namespace rag6d::nn
