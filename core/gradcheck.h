#pragma once
// Numeric gradient check (as dlib's layer tests): for a random r, the analytic gradient of
// f(x) = <op(x), r> is compared with central differences in float64. Leaf gradients are
// pre-filled with a sentinel, so a backward that assigns instead of accumulating is caught.
#include <functional>
#include <string>
#include <vector>

#include "core/tensor.h"

namespace rag6d {

struct GradcheckOptions {
  double eps = 1e-6;
  double atol = 1e-6;
  double rtol = 1e-4;
  uint64_t seed = 1;
};

struct GradcheckResult {
  bool ok = true;
  std::string message;  // the first mismatch: input, element, analytic vs numeric
  double max_abs_error = 0;
};

using GradcheckFn = std::function<Tensor(const std::vector<Tensor>&)>;

// Checks every input that requires grad; inputs are converted to float64 first (others are
// passed through as constants, also converted).
GradcheckResult gradcheck(const GradcheckFn& f, const std::vector<Tensor>& inputs,
                          const GradcheckOptions& options = {});

}  // namespace rag6d
