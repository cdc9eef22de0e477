#include <cmath>

#include "core/strided.h"
#include "nn/optim.h"

namespace rag6d::nn {

Adam::Adam(std::vector<ParamGroup> groups, double beta1, double beta2, double eps)
    : Adam(std::move(groups), beta1, beta2, eps, false) {}

Adam::Adam(std::vector<ParamGroup> groups, double beta1, double beta2, double eps, bool decoupled)
    : Optimizer(std::move(groups)), beta1_(beta1), beta2_(beta2), eps_(eps), decoupled_weight_decay_(decoupled) {}

void Adam::update(Tensor& param, const Tensor& grad, ParamState& state, const ParamGroup& group) {
  Tensor& exp_avg = buffer(state, "exp_avg", param);
  Tensor& exp_avg_sq = buffer(state, "exp_avg_sq", param);
  const double t = static_cast<double>(state.step);
  const double step_size = group.lr / (1 - std::pow(beta1_, t));
  const double bias_correction2_sqrt = std::sqrt(1 - std::pow(beta2_, t));
  const double decay = decoupled_weight_decay_ ? 1 - group.lr * group.weight_decay : 1;
  const double l2 = decoupled_weight_decay_ ? 0 : group.weight_decay;
  dispatch(param.dtype(), [&](auto zero) {
    using T = decltype(zero);
    T* p = param.data<T>();
    const T* g = grad.data<T>();
    T* m = exp_avg.data<T>();
    T* v = exp_avg_sq.data<T>();
    for (int64_t j = 0; j < param.numel(); ++j) {
      const double gj = g[j] + l2 * p[j];
      m[j] = static_cast<T>(beta1_ * m[j] + (1 - beta1_) * gj);
      v[j] = static_cast<T>(beta2_ * v[j] + (1 - beta2_) * gj * gj);
      const double denom = std::sqrt(static_cast<double>(v[j])) / bias_correction2_sqrt + eps_;
      p[j] = static_cast<T>(p[j] * decay - step_size * m[j] / denom);
    }
  });
}

}  // namespace rag6d::nn
