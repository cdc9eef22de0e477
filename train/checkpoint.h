#pragma once
// Training checkpoints: one safetensors file holding the model's state dict ("model.<name>"), the
// optimizer's state ("optimizer.<key>") and, as metadata, the step, the RNG state and the run
// config, so that `rag6d train --resume` continues the same run and `rag6d infer` rebuilds the
// same network. Written atomically (temp + rename): a kill never leaves a corrupt checkpoint.
#include <string>

#include "nn/module.h"
#include "nn/optim.h"

namespace rag6d {

struct CheckpointInfo {
  int64_t step = 0;         // optimizer steps taken
  std::string config_json;  // the run config the checkpoint was trained with
  std::string rng_state;    // the trainer's Generator, serialised
  double loss = 0;          // the training loss at that step
};

void save_checkpoint(const std::string& path, const nn::Module& model, const nn::Optimizer* optimizer,
                     const CheckpointInfo& info);

// Loads the model (strict: every key must match) and, when given, the optimizer state; throws
// naming the file and the mismatching keys.
CheckpointInfo load_checkpoint(const std::string& path, nn::Module& model, nn::Optimizer* optimizer);

// Reads only the metadata (e.g. the config of a checkpoint for inference).
CheckpointInfo read_checkpoint_info(const std::string& path);

}  // namespace rag6d
