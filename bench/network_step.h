#pragma once
// The network benchmarks of rag6d-bench --step CONFIG, on random inputs and a random knowledge
// base of the config's shape (no dataset needed):
//  - a training step as train/trainer.cpp runs it: forward at the batch size, InfoNCE (n_pos
//    positives, n_neg negatives per image) + mask loss, backward, Adam update;
//  - inference of one object: the network forward of one crop (batch norms folded, as inference
//    runs it; also timed unfolded), and the pose module
//    (pose/estimate_pose.h, with the config's infer settings) on a synthetic query image of the
//    crop size and embedding width with infer.surface_points keys, where the object is visible and
//    the correspondences are 50% outliers (random weights would give no mask to work on).
#include <string>

#include "bench/timing.h"
#include "train/inference_timings.h"

namespace rag6d::bench {

struct StepResult {
  int batch = 0;
  Timing train_step, forward_one_crop, forward_one_crop_unfolded, pose;  // pose: estimate_pose alone
  // The stages of `rag6d infer` (train/inference_timings.h) over the repeats of forward + pose.
  std::vector<StageTiming> stages;
};

// batch <= 0: the config's train.batch. forward_only: only the forward of one crop (folded and
// unfolded), e.g. for the paper-size network, whose training step needs more memory than a laptop.
StepResult run_network_step(const std::string& config_path, int batch, int repeat, bool forward_only = false);

}  // namespace rag6d::bench
