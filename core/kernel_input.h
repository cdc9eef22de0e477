#pragma once
// Internal: the contiguous layout that kernels read, made outside the autograd graph.
#include "core/autograd.h"

namespace rag6d {

// t itself when contiguous (or undefined), else a contiguous copy that records no autograd node:
// the op that reads it records its own node against the original input.
inline Tensor contiguous_for_kernel(const Tensor& t) {
  NoGradGuard no_grad;
  return t.defined() ? t.contiguous() : t;
}

}  // namespace rag6d
