#pragma once
// SurfEmb's pose score, higher is better:
//   score = mean over usable pixels of log p(mask(x) = rendered(x)) / ln 2
//         + mean over covered usable pixels of log P(k_visible(x) | x) / ln M,
// where rendered(x) says whether a surface point is visible at x (surface_projection.h) and
// k_visible(x) is that point. The first term rewards silhouette agreement, the second agreement of
// the visible surface with the per-pixel correspondence distributions. mask(x) is the whole-silhouette
// mask when the network predicts one (model.whole_mask), else the visible mask as in SurfEmb, which
// counts an occluded object's hidden pixels as disagreement and so favours poses too far away.
#include <vector>

#include "pose/correspondence_distribution.h"
#include "pose/surface_projection.h"

namespace rag6d {

class PoseScorer {
 public:
  // Keeps references: distribution and object must outlive the scorer. `camera` is at the
  // distribution's resolution.
  PoseScorer(const CorrespondenceDistribution& distribution, const ObjectKeys& object, const Intrinsics& camera);

  // -infinity when no usable pixel is covered. `scratch` is reused between calls.
  double score(const Pose& pose, PointZBuffer& scratch) const;
  // Scores in parallel (OpenMP), one result per pose, in order.
  std::vector<double> score_all(const std::vector<Pose>& poses) const;

 private:
  const CorrespondenceDistribution& distribution_;
  const ObjectKeys& object_;
  Intrinsics camera_;
  double log_m_;
  double outside_sum_ = 0;          // sum over usable pixels of log p(outside)
  std::vector<float> inside_gain_;  // log p(inside) - log p(outside) per pixel, 0 if unusable
  int usable_count_ = 0;
};

}  // namespace rag6d
