#pragma once
// SurfEmb-style pose estimation from query embeddings, mask logits and object keys:
//   correspondence distribution -> sampled 4-point hypotheses (P3P) -> pruning -> scoring ->
//   refinement of the best pose.
// Bad input shapes throw std::invalid_argument; inputs that simply contain no object (empty mask,
// too few usable pixels, no plausible hypothesis) give found = false with a reason.
#include <string>

#include "pose/hypotheses.h"
#include "pose/refinement.h"

namespace rag6d {

struct PoseEstimationConfig {
  HypothesisConfig hypotheses;        // 10000 drawn, 1000 scored, alpha 1.5, spread 0.1, depth range, seed
  int down_sample = 1;                // keep every n-th pixel before everything else (SurfEmb: 3)
  float min_mask_probability = 0.5f;  // pixels that correspondences are sampled from
  int key_chunk = 2048;               // keys per logit tile: bounds memory to 128 x key_chunk floats per thread
  bool refine = true;
  RefinementConfig refinement;
};

// Wall time of each stage; 0 for stages that did not run.
struct PoseEstimationTimings {
  double distribution_ms = 0;  // P(k|x) normalisers over all keys, mask pixels
  double sampling_ms = 0;      // 4 * hypotheses correspondences drawn
  double p3p_ms = 0;           // solving and pruning the hypotheses
  double scoring_ms = 0, refinement_ms = 0;
};

struct PoseEstimate {
  bool found = false;
  std::string reason;  // why not, when !found
  Pose pose;           // the refined best hypothesis (the hypothesis itself when refinement is off)
  Pose hypothesis;     // the best-scoring hypothesis
  double score = 0;    // its score (hypothesis_scoring.h): the BOP confidence
  int candidate_pixels = 0;
  HypothesisCounts counts;
  RefinementResult refinement;
  PoseEstimationTimings timings;
};

// `crop` are the intrinsics of the query image (full resolution, before down-sampling).
PoseEstimate estimate_pose(const QueryImage& query, const ObjectKeys& object, const Intrinsics& crop,
                           const PoseEstimationConfig& config = {});

}  // namespace rag6d
