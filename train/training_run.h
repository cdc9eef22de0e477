#pragma once
// The state of one `rag6d train` run around its training step (train/trainer.cpp): the model and
// its optimizer, the data and its loader, the data-parallel group, and the run folder (opened
// fresh or resumed from its checkpoint; log.jsonl, checkpoints, loss curve). Rank 0 alone reads and
// writes the run folder.
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "nn/optim.h"
#include "train/data_loader.h"
#include "train/data_parallel.h"
#include "train/knowledge_base_views.h"
#include "train/run_model.h"
#include "train/trainer.h"
#include "train/training_data.h"

namespace rag6d {

// The losses of one step, averaged over the whole batch (every process's shard).
struct StepLosses {
  double total = 0, infonce = 0, mask = 0;
  double whole_mask = NAN;  // NaN without model.whole_mask
  double retrieval = NAN;   // NaN without train.retrieval_weight
};

class TrainingRun {
 public:
  // Opens the run folder (or resumes its checkpoint), builds the model, optimizer and data loader.
  TrainingRun(const LoadedConfig& config, const TrainOptions& options);

  const TrainConfig& settings() const { return config_.config.train; }
  int64_t first_step() const { return first_step_; }
  double resumed_loss() const { return resumed_loss_; }  // the checkpoint's loss (0 for a new run)
  bool out_of_time() const;  // the --minutes budget is spent (on any process)
  TrainingBatch next_batch();
  // kb.features = "network": recomputes the KB features before steps that are multiples of
  // kb.refresh_every (a new run's were computed, F_b' with them, when it was opened).
  void refresh_knowledge(int64_t step);

  // The step's log line (every train.log_every steps and at the last one).
  void log_step(int64_t step, const StepLosses& losses);
  // Writes the checkpoint of the model after `step` steps, the validation loss and the loss curve.
  void save_checkpoint(int64_t step, double loss);
  // What a stop for a NaN or inf leaves, for the error message.
  std::string kept_checkpoint() const;
  double seconds() const;

  // Declared in the order the constructor builds them.
 private:
  const LoadedConfig& config_;
  const TrainOptions options_;

 public:
  DataParallel parallel;

 private:
  bool root_;
  std::string out_dir_, checkpoint_, log_path_;
  RunModel run_model_;

 public:
  Rag6dModel& model;
  std::vector<Tensor> trainable;  // the parameters that require grad
  nn::Adam adam;

 private:
  int64_t first_step_ = 0;
  double resumed_loss_ = 0;
  TrainingData data_;
  std::map<int, KnowledgeBaseViews> knowledge_views_;  // kb.features = "network"
  std::unique_ptr<DataLoader> loader_;
  std::ofstream log_;
  std::chrono::steady_clock::time_point start_;
};

// One step's losses of a batch: InfoNCE of the queries against the keys, the mask loss and, when
// weighted, the retrieval loss.
struct Losses {
  Tensor total, infonce, mask;
  Tensor whole_mask;     // with model.whole_mask; weighted as the visible mask's loss
  Tensor retrieval;      // with train.retrieval_weight > 0
  NetworkOutput output;  // what they were computed from
};
Losses compute_losses(Rag6dModel& model, const TrainingBatch& batch, const TrainConfig& train);

}  // namespace rag6d
