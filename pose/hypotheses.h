#pragma once
// Pose hypotheses from sampled correspondences (SurfEmb): each hypothesis is 4 (pixel, point)
// pairs drawn from the joint distribution; the first three are solved in closed form (pose/p3p.h),
// the fourth picks among its up to four solutions. Implausible hypotheses are pruned.
#include <cstdint>
#include <vector>

#include "pose/correspondence_distribution.h"

namespace rag6d {

struct HypothesisConfig {
  int count = 10000;                    // 4-point sets drawn
  int max_kept = 1000;                  // hypotheses kept (first in sample order) for scoring
  double alpha = 1.5;                   // sharpening of (P(k|x) p_mask(x))
  double min_spread = 0.1;              // min pairwise distance of the 3 solved pixels / crop size
  double min_projected_diameter = 0.2;  // the diameter at the hypothesis' depth must project to at
  double max_projected_diameter = 4.0;  // least / most this fraction of the crop size
  uint64_t seed = 0;
};

// Why hypotheses were dropped, for diagnostics. `sampled` counts the hypotheses solved: solving
// stops once max_kept are valid (rounded up to a round of 1024), as later ones would not be kept.
struct HypothesisCounts {
  int sampled = 0, too_clustered = 0, unsolved = 0, depth_out_of_range = 0, facing_away = 0, valid = 0;
};

struct HypothesisSet {
  std::vector<Pose> poses;  // at most max_kept
  HypothesisCounts counts;
};

// `camera` is at the distribution's resolution; candidate_pixels are usable pixels to sample from.
// Draws 4 * config.count correspondences (correspondence_sampling.h), then solves them
// (solve_hypotheses). Solving runs in parallel on the pool; the result is deterministic for a seed.
HypothesisSet generate_hypotheses(const CorrespondenceDistribution& distribution,
                                  const std::vector<int>& candidate_pixels, const ObjectKeys& object,
                                  const Intrinsics& camera, const HypothesisConfig& config);

// The solving half: hypothesis h is drawn[4h .. 4h + 3]; config.count hypotheses.
HypothesisSet solve_hypotheses(const std::vector<Correspondence>& drawn, int image_width, const ObjectKeys& object,
                               const Intrinsics& camera, const HypothesisConfig& config);

}  // namespace rag6d
