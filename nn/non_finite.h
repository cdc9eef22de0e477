#pragma once
// Finding NaN and inf in a module, so that training stops at the first non-finite gradient or
// parameter and names it (blocks.3.attn.qkv.weight) instead of writing a checkpoint full of NaN.
#include <string>

#include "core/tensor.h"
#include "nn/module.h"

namespace rag6d::nn {

bool all_finite(const Tensor& t);

// The name of the first parameter (in named_parameters() order) whose gradient, or whose value,
// holds a NaN or an inf; "" when there is none. Parameters without a gradient are skipped.
std::string first_non_finite_gradient(const Module& module);
std::string first_non_finite_parameter(const Module& module);

}  // namespace rag6d::nn
