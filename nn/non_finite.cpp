#include "nn/non_finite.h"

#include <cmath>

namespace rag6d::nn {

namespace {
template <typename T>
bool all_finite(const T* v, int64_t n) {
  for (int64_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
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
