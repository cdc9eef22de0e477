#pragma once
// Data-parallel training over the processes of a ProcessGroup (train/process_group.h). Each
// process trains on its shard of every global batch (LoaderOptions::rank / ranks) and the
// processes stay in lockstep:
//   - at the start, the root's parameters, buffers, optimizer state and step go to every process;
//   - every step, a process back-propagates weight() x its shard's mean loss, so that the sum of
//     the gradients over the processes is the gradient of the whole batch's mean loss whatever
//     batch % K is; sum_gradients adds them up, and every process takes the same optimizer step;
//   - BatchNorm layers use their process's shard statistics, or with synchronise_batchnorm the
//     whole batch's (then K processes compute what one process computes on the whole batch).
// With one process every call returns at once: single-process training is unchanged.
#include <string>
#include <vector>

#include "nn/module.h"
#include "nn/optim.h"
#include "train/process_group.h"

namespace rag6d {

class DataParallel {
 public:
  // Throws unless every process gets at least one item of the global batch.
  DataParallel(ProcessGroup& group, int global_batch);

  int rank() const { return group_.rank(); }
  int size() const { return group_.size(); }
  bool is_root() const { return group_.is_root(); }
  // This process's share of the global batch (shard items / batch items).
  double weight() const { return weight_; }

  // Makes every process start from the root's state (and its resume step).
  void broadcast_state(nn::Module& model, nn::Optimizer& optimizer, int64_t& step) const;
  // The root's values of `tensors` (contiguous float32, the same shapes everywhere) to every process.
  void broadcast_values(const std::vector<Tensor>& tensors, const char* what) const;
  // Throws (on every process) unless all processes have the same `value`, e.g. the run config.
  void require_same(const std::string& value, const std::string& what) const;
  // Throws (on every process) unless the trainable parameters are bit-identical everywhere.
  void require_same_parameters(const std::vector<Tensor>& params) const;

  // Whether any process passes true: for decisions all processes must take together (a time limit).
  bool any(bool local) const;
  // Whole-batch means from this shard's means (e.g. the loss terms for the log).
  std::vector<double> batch_means(std::vector<double> shard_means) const;
  // Sums every gradient over the processes, in flat float32 buckets of about 4 MB. A parameter
  // without a gradient here (unused by this shard) counts as zero, and stays without one only
  // when no process has a gradient for it (the optimizer then skips it, as in one process).
  void sum_gradients(const std::vector<Tensor>& params) const;
  // Every BatchNorm layer of `model` normalises with whole-batch statistics from now on.
  void synchronise_batchnorm(nn::Module& model) const;

 private:
  ProcessGroup& group_;
  double weight_ = 1;
};

}  // namespace rag6d
