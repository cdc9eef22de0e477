#include "nn/norm.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "core/autograd.h"
#include "core/ops.h"

namespace rag6d::nn {

namespace {
void require_channels(const Tensor& x, int64_t channels, int64_t dim, const std::string& layer) {
  if (x.dim() <= dim || x.size(dim) != channels)
    throw std::invalid_argument(layer + ": expected " + std::to_string(channels) + " features in dimension " +
                                std::to_string(dim) + ", got input " + shape_str(x.shape()));
}
}  // namespace

BatchNorm::BatchNorm(int64_t features, double eps_, double momentum_, std::vector<int64_t> ranks, const char* name)
    : num_features(features), eps(eps_), momentum(momentum_), ranks_(std::move(ranks)), name_(name) {
  weight = ones({features});
  bias = zeros({features});
  running_mean = zeros({features});
  running_var = ones({features});
  num_batches_tracked = zeros({});
  register_parameter("weight", &weight);
  register_parameter("bias", &bias);
  register_buffer("running_mean", &running_mean);
  register_buffer("running_var", &running_var);
  register_buffer("num_batches_tracked", &num_batches_tracked);
}

Tensor BatchNorm::forward(const Tensor& x) {
  if (std::find(ranks_.begin(), ranks_.end(), x.dim()) == ranks_.end())
    throw std::invalid_argument(std::string(name_) + ": unexpected input rank " + shape_str(x.shape()));
  require_channels(x, num_features, 1, name_);
  if (folded_) {
    if (is_training())
      throw std::logic_error(std::string(name_) + ": folded into its convolution for inference; it cannot train");
    return x;
  }
  if (is_training()) {
    NoGradGuard no_grad;
    num_batches_tracked.fill_(num_batches_tracked.item() + 1);
  }
  if (is_training() && all_sum)
    return sync_batch_norm(x, running_mean, running_var, weight, bias, all_sum, momentum, eps);
  return batch_norm(x, running_mean, running_var, weight, bias, is_training(), momentum, eps);
}

std::pair<Tensor, Tensor> BatchNorm::eval_scale_and_shift() const {
  NoGradGuard no_grad;
  const Tensor scale = div(weight, sqrt(add(running_var, eps)));
  return {scale, sub(bias, mul(running_mean, scale))};
}

void BatchNorm::mark_folded() {
  NoGradGuard no_grad;
  weight.fill_(1);
  bias.fill_(0);
  running_mean.fill_(0);
  running_var.fill_(1 - eps);  // 1 / sqrt(var + eps) = 1
  folded_ = true;
}

LayerNorm::LayerNorm(int64_t dim, double eps_) : eps(eps_) {
  weight = ones({dim});
  bias = zeros({dim});
  register_parameter("weight", &weight);
  register_parameter("bias", &bias);
}

Tensor LayerNorm::forward(const Tensor& x) {
  require_channels(x, weight.size(0), x.dim() - 1, "LayerNorm");
  return layer_norm(x, weight, bias, eps);
}

GroupNorm::GroupNorm(int groups_, int64_t channels, double eps_) : groups(groups_), eps(eps_) {
  if (groups <= 0 || channels % groups)
    throw std::invalid_argument("GroupNorm: " + std::to_string(channels) + " channels are not divisible into " +
                                std::to_string(groups) + " groups");
  weight = ones({channels});
  bias = zeros({channels});
  register_parameter("weight", &weight);
  register_parameter("bias", &bias);
}

Tensor GroupNorm::forward(const Tensor& x) {
  require_channels(x, weight.size(0), 1, "GroupNorm");
  return group_norm(x, groups, weight, bias, eps);
}

}  // namespace rag6d::nn
