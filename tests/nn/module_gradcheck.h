#pragma once
// Gradient check of a module: its inputs and every trainable parameter are the checked leaves.
// The module is converted to float64 and its parameter slots are pointed at gradcheck's copies,
// so the numeric differences see every parameter.
#include <catch2/catch.hpp>
#include <functional>
#include <vector>

#include "core/gradcheck.h"
#include "nn/module.h"

namespace rag6d::test {

using ModuleForward = std::function<Tensor(const std::vector<Tensor>& inputs)>;

inline GradcheckResult module_gradcheck(nn::Module& module, const std::vector<Tensor>& inputs,
                                        const ModuleForward& forward) {
  module.to(DType::F64);
  std::vector<Tensor*> slots;
  std::vector<Tensor> all = inputs;
  for (auto& slot : module.named_slots())
    if (slot.is_parameter && slot.tensor->requires_grad()) {
      slots.push_back(slot.tensor);
      all.push_back(*slot.tensor);
    }
  const size_t n = inputs.size();
  auto f = [&](const std::vector<Tensor>& x) {
    for (size_t k = 0; k < slots.size(); ++k) *slots[k] = x[n + k];
    return forward(std::vector<Tensor>(x.begin(), x.begin() + n));
  };
  return gradcheck(f, all);
}

}  // namespace rag6d::test

#define CHECK_MODULE_GRADS(module, inputs, forward)                              \
  do {                                                                           \
    const auto result_ = rag6d::test::module_gradcheck(module, inputs, forward); \
    INFO(result_.message);                                                       \
    CHECK(result_.ok);                                                           \
  } while (0)
