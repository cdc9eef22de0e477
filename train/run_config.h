#pragma once
// One run config file (SPEC §3): the dataset, model, kb, train, infer and eval sections. Every key
// has a default (the structs below; `rag6d config --defaults` prints them all, `rag6d config --check
// FILE` a file with its defaults filled in); an unknown key or a value of the wrong type is an error
// naming the key and the file. Paths are relative to the config file's folder.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "models/model_config.h"
#include "train/augment.h"

namespace rag6d {

struct DatasetConfig {
  std::string root = "data";      // a BOP dataset folder (models/, train split, test split)
  std::string models = "models";  // relative to root
  std::string train_split = "train";
  std::string test_split = "test";
  std::vector<int> obj_ids;       // empty: every object of models_info.json
  double min_visib_fract = 0.1;   // training instances below this visibility are skipped
  int min_px_count_visib = 1024;  // ... and below this many visible pixels
  double crop_scale = 1.2;        // crop side = crop_scale x the larger side of the visible box
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(DatasetConfig, root, models, train_split, test_split, obj_ids,
                                                min_visib_fract, min_px_count_visib, crop_scale)

struct TrainConfig {
  std::string out = "runs/run";  // checkpoints, log.jsonl, loss curve
  int batch = 32;
  int steps = 100000;
  double lr = 3e-5;
  int warmup_steps = 100;  // linear warm-up, then constant
  int decay_steps = 0;     // the last decay_steps before `steps`: lr falls linearly towards 0
  int n_pos = 2048, n_neg = 2048;
  double key_noise = 1e-3;
  double mask_weight = 1.0;      // alpha
  // Weight of the retrieval loss (rag6d variant; models/losses.h); 0, the paper, leaves ReSPC's
  // cross-attention to learn from the other losses alone.
  double retrieval_weight = 0;
  std::string mask_loss = "l1";  // "l1" on the sigmoid (the paper) or "bce" on the logits (SurfEmb)
  double grad_clip = 0;          // max global gradient norm; 0 = off
  bool augment = true;           // rotated-mask crops and the photometric augmentations below
  AugmentConfig augmentation;
  int checkpoint_every = 1000;
  int log_every = 10;
  int validation_images = 0;  // held-out training images for a validation loss; 0 = none
  int workers = 2;            // data-loading threads
  uint64_t seed = 0;
  // Data-parallel runs (mpirun -np K): BatchNorm statistics over the whole batch instead of each
  // process's shard (train/data_parallel.h).
  bool sync_batchnorm = false;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TrainConfig, out, batch, steps, lr, warmup_steps, decay_steps, n_pos,
                                                n_neg, key_noise, mask_weight, retrieval_weight, mask_loss, grad_clip,
                                                augment, augmentation, checkpoint_every, log_every, validation_images,
                                                workers, seed, sync_batchnorm)

struct InferConfig {
  int hypotheses = 10000;  // 4-point correspondence sets sampled
  int scored = 1000;       // hypotheses kept for scoring
  double alpha = 1.5;      // sharpening of the correspondence distribution
  int downsample = 3;      // query image stride for sampling (SurfEmb: 3)
  int surface_points = 20000;
  bool refine = true;              // L-BFGS refinement of the best hypothesis on the RGB evidence
  bool rotation_ensemble = false;  // also run the crop rotated by 90, 180, 270 degrees; keep the best-scoring pose
  bool depth = false;              // RGB-D: the depth step along the viewing ray (needs the split's depth images)
  bool icp = true;                 // ... followed by point-to-plane ICP (with depth only)
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(InferConfig, hypotheses, scored, alpha, downsample, surface_points,
                                                refine, rotation_ensemble, depth, icp)

struct EvalConfig {
  std::vector<std::string> errors = {"vsd", "mssd", "mspd"};
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(EvalConfig, errors)

struct RunConfig {
  DatasetConfig dataset;
  ModelConfig model;
  KbConfig kb;
  TrainConfig train;
  InferConfig infer;
  EvalConfig eval;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(RunConfig, dataset, model, kb, train, infer, eval)

struct LoadedConfig {
  RunConfig config;
  std::string path;      // the file
  std::string base_dir;  // its folder: relative paths resolve against it
  std::string resolve(const std::string& relative) const;
};

// Reads, validates (keys, types, relations between values) and returns a run config; throws
// ConfigError naming the file and the key.
LoadedConfig load_run_config(const std::string& path);
nlohmann::json default_run_config();

}  // namespace rag6d
