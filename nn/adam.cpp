#include <cmath>

#include "core/parallel.h"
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
  // In the parameter's precision, as PyTorch does, with the constants hoisted out of the loop, so
  // that it vectorises (with -fno-math-errno: std::sqrt then needs no branch) and runs on the pool.
  dispatch(param.dtype(), [&](auto zero) {
    using T = decltype(zero);
    T* p = param.data<T>();
    const T* g = grad.data<T>();
    T* m = exp_avg.data<T>();
    T* v = exp_avg_sq.data<T>();
    const T b1 = T(beta1_), b2 = T(beta2_), a1 = T(1 - beta1_), a2 = T(1 - beta2_), eps = T(eps_);
    const T lr = T(step_size), inv_bc2 = T(1 / bias_correction2_sqrt), keep = T(decay), l2_t = T(l2);
    // By value: pointers reached through the closure could alias the stores and block vectorising.
    parallel_for(param.numel(), 8, [=](int64_t begin, int64_t end) {
      for (int64_t j = begin; j < end; ++j) {
        const T gj = g[j] + l2_t * p[j];
        const T mj = b1 * m[j] + a1 * gj, vj = b2 * v[j] + a2 * gj * gj;
        m[j] = mj;
        v[j] = vj;
        p[j] = p[j] * keep - lr * mj / (std::sqrt(vj) * inv_bc2 + eps);
      }
    });
  });
}

}  // namespace rag6d::nn
