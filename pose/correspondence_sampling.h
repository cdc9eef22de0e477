#pragma once
// Drawing 2D-3D correspondences from the joint distribution of SurfEmb:
//   p(x, k) proportional to (P(k | x) p_mask(x))^alpha,
// sampled as a pixel from its marginal, then a key from the pixel's sharpened conditional: one pass
// over the pixels' logits keeps sums of blocks of keys, and a draw recomputes only the block it lands in.
#include <cstdint>
#include <vector>

#include "pose/correspondence_distribution.h"

namespace rag6d {

// Draws `count` independent correspondences among the given candidate pixels (all usable).
// Deterministic for a seed, whatever the number of threads. alpha > 1 sharpens the distribution.
std::vector<Correspondence> sample_correspondences(const CorrespondenceDistribution& distribution,
                                                   const std::vector<int>& candidate_pixels, int count, double alpha,
                                                   uint64_t seed);

}  // namespace rag6d
