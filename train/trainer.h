#pragma once
// `rag6d train`: Adam with linear warm-up on InfoNCE + alpha * mask L1 (SPEC §1.5), from a run
// config. The run folder (train.out) holds checkpoint.safetensors (atomic, every
// train.checkpoint_every steps and at the end), log.jsonl (one line per logged step) and
// loss_curve.png. Randomness is a function of (train.seed, step) and the data loader's
// (seed, batch index), so a resumed run continues exactly where the checkpoint left it.
// A non-finite loss or gradient stops the run with a message naming the step and the first
// non-finite tensor, and keeps the last good checkpoint.
// Under mpirun (train/data_parallel.h) every process trains on its shard of each batch of
// train.batch items; rank 0 alone writes the run folder, and the checkpoint does not depend on the
// number of processes (resume with any).
#include <string>

#include "train/run_config.h"

namespace rag6d {

struct TrainOptions {
  bool resume = false;     // continue from train.out/checkpoint.safetensors
  double max_minutes = 0;  // stop (with a checkpoint) after this long; 0 = run all train.steps
};

struct TrainResult {
  int64_t first_step = 0, last_step = 0;  // steps [first_step, last_step) were run here
  double last_loss = 0;
  double seconds = 0;
  std::string checkpoint;
};

TrainResult train_run(const LoadedConfig& config, const TrainOptions& options);

// Paths inside the run folder.
std::string run_checkpoint_path(const LoadedConfig& config);
std::string run_log_path(const LoadedConfig& config);

}  // namespace rag6d
