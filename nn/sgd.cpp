#include <stdexcept>

#include "core/strided.h"
#include "nn/optim.h"

namespace rag6d::nn {

SGD::SGD(std::vector<ParamGroup> groups, double momentum, double dampening, bool nesterov)
    : Optimizer(std::move(groups)), momentum_(momentum), dampening_(dampening), nesterov_(nesterov) {
  if (nesterov && (momentum <= 0 || dampening != 0))
    throw std::invalid_argument("SGD: nesterov needs momentum > 0 and zero dampening");
}

void SGD::update(Tensor& param, const Tensor& grad, ParamState& state, const ParamGroup& group) {
  Tensor* momentum_buffer = momentum_ != 0 ? &buffer(state, "momentum_buffer", param) : nullptr;
  const bool first = state.step == 1;
  dispatch(param.dtype(), [&](auto zero) {
    using T = decltype(zero);
    T* p = param.data<T>();
    const T* g = grad.data<T>();
    T* b = momentum_buffer ? momentum_buffer->data<T>() : nullptr;
    for (int64_t j = 0; j < param.numel(); ++j) {
      double d = g[j] + group.weight_decay * p[j];
      if (b) {
        b[j] = static_cast<T>(first ? d : momentum_ * b[j] + (1 - dampening_) * d);
        d = nesterov_ ? d + momentum_ * b[j] : b[j];
      }
      p[j] = static_cast<T>(p[j] - group.lr * d);
    }
  });
}

}  // namespace rag6d::nn
