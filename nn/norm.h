#pragma once
// Normalisation layers with PyTorch's names and defaults: BatchNorm1d/2d (weight, bias,
// running_mean, running_var, num_batches_tracked; momentum 0.1, eps 1e-5; training mode uses and
// updates batch statistics, eval mode uses the running ones), LayerNorm and GroupNorm.
#include <utility>

#include "core/ops.h"
#include "nn/module.h"

namespace rag6d::nn {

class BatchNorm : public Layer {
 public:
  Tensor forward(const Tensor& x) override;

  // Eval mode as y = x * scale + shift per feature: the affine a preceding convolution absorbs
  // when the batch norm is folded (nn/batchnorm_folding.h).
  std::pair<Tensor, Tensor> eval_scale_and_shift() const;
  // After its affine went into the preceding convolution: the statistics become the identity (so
  // the state dict still describes the folded network) and forward passes x through. Inference only:
  // training mode then throws.
  void mark_folded();
  bool is_folded() const { return folded_; }

  int64_t num_features;
  double eps, momentum;
  Tensor weight, bias, running_mean, running_var;
  // Counted as PyTorch does (stored as float32: our tensors have no integer dtype).
  Tensor num_batches_tracked;
  // When set, training mode normalises with the statistics of the whole batch across data-parallel
  // processes (sync_batch_norm in core/ops.h; train/data_parallel.h sets it).
  AllSum all_sum;

 protected:
  // Accepted input ranks, e.g. {2, 3} for BatchNorm1d.
  BatchNorm(int64_t num_features, double eps, double momentum, std::vector<int64_t> ranks, const char* name);

 private:
  std::vector<int64_t> ranks_;
  const char* name_;
  bool folded_ = false;
};

// (N, C) or (N, C, L)
class BatchNorm1d : public BatchNorm {
 public:
  explicit BatchNorm1d(int64_t num_features, double eps = 1e-5, double momentum = 0.1)
      : BatchNorm(num_features, eps, momentum, {2, 3}, "BatchNorm1d") {}
};

// (N, C, H, W)
class BatchNorm2d : public BatchNorm {
 public:
  explicit BatchNorm2d(int64_t num_features, double eps = 1e-5, double momentum = 0.1)
      : BatchNorm(num_features, eps, momentum, {4}, "BatchNorm2d") {}
};

// Over the last dimension (size `dim`), with elementwise affine weight and bias.
class LayerNorm : public Layer {
 public:
  explicit LayerNorm(int64_t dim, double eps = 1e-5);
  Tensor forward(const Tensor& x) override;

  double eps;
  Tensor weight, bias;
};

class GroupNorm : public Layer {
 public:
  GroupNorm(int groups, int64_t channels, double eps = 1e-5);
  Tensor forward(const Tensor& x) override;

  int groups;
  double eps;
  Tensor weight, bias;
};

}  // namespace rag6d::nn
