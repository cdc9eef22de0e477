#include "nn/init.h"

#include <cmath>
#include <stdexcept>

#include "core/strided.h"

namespace rag6d::nn::init {

namespace {
int64_t receptive_field(const Tensor& w) {
  if (w.dim() < 2)
    throw std::invalid_argument("init: fan in/out need a weight of rank >= 2, got " + shape_str(w.shape()));
  int64_t r = 1;
  for (int64_t d = 2; d < w.dim(); ++d) r *= w.size(d);
  return r;
}
}  // namespace

int64_t fan_in(const Tensor& weight) { return weight.size(1) * receptive_field(weight); }
int64_t fan_out(const Tensor& weight) { return weight.size(0) * receptive_field(weight); }

Tensor& kaiming_uniform_(Tensor& weight, double a, Generator& gen) {
  const double gain = std::sqrt(2.0 / (1.0 + a * a));
  const double bound = gain * std::sqrt(3.0 / static_cast<double>(fan_in(weight)));
  return uniform_(weight, -bound, bound, gen);
}

Tensor& kaiming_normal_fan_out_relu_(Tensor& weight, Generator& gen) {
  return normal_(weight, 0.0, std::sqrt(2.0 / static_cast<double>(fan_out(weight))), gen);
}

Tensor& xavier_uniform_(Tensor& weight, Generator& gen) {
  const double bound = std::sqrt(6.0 / static_cast<double>(fan_in(weight) + fan_out(weight)));
  return uniform_(weight, -bound, bound, gen);
}

Tensor& trunc_normal_(Tensor& t, double std, Generator& gen, double lo, double hi) {
  std::normal_distribution<double> dist(0.0, std);
  dispatch(t.dtype(), [&](auto zero) {
    using T = decltype(zero);
    T* p = static_cast<T*>(t.storage()->data);
    for_each_offset(t, [&](int64_t o) {
      double v;
      do v = dist(gen.engine());
      while (v < lo || v > hi);
      p[o] = static_cast<T>(v);
    });
  });
  ++t.storage()->version;
  return t;
}

void linear_default_(Tensor& weight, Tensor& bias, Generator& gen) {
  kaiming_uniform_(weight, std::sqrt(5.0), gen);
  if (bias.defined()) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(fan_in(weight)));
    uniform_(bias, -bound, bound, gen);
  }
}

}  // namespace rag6d::nn::init
