#include "nn/linear.h"

#include "core/ops.h"
#include "core/random.h"
#include "nn/init.h"

namespace rag6d::nn {

Linear::Linear(int64_t in_features, int64_t out_features, bool with_bias) {
  weight = Tensor::empty({out_features, in_features});
  if (with_bias) bias = Tensor::empty({out_features});
  init::linear_default_(weight, bias, default_generator());
  register_parameter("weight", &weight);
  register_parameter("bias", &bias);
}

Tensor Linear::forward(const Tensor& x) { return linear(x, weight, bias); }

}  // namespace rag6d::nn
