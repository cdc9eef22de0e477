#pragma once
// The refinement objective: for a fixed set of surface points j, the mean of log P(k_j | x) read at
// the sub-pixel projection x of each point, bilinearly interpolated between the four neighbouring
// pixels (the interpolation of q_x . k_j - lse_x). Points whose neighbourhood leaves the image or
// touches an unusable pixel count as the uniform distribution (-ln M) with zero gradient, so the
// mean stays over a fixed set.
#include <vector>

#include "pose/correspondence_distribution.h"

namespace rag6d {

class CorrespondenceObjective {
 public:
  // Keeps references; `camera` is at the distribution's resolution.
  CorrespondenceObjective(const CorrespondenceDistribution& distribution, const ObjectKeys& object,
                          const Intrinsics& camera, std::vector<int> points);

  const std::vector<int>& points() const { return points_; }

  // Mean log-probability for the points at camera-frame positions `camera_points` (3 x points, one
  // column per entry of points()). If `gradient` is given it receives d value / d camera_points.
  double evaluate(const Eigen::Matrix3Xd& camera_points, Eigen::Matrix3Xd* gradient) const;

 private:
  const CorrespondenceDistribution& distribution_;
  const ObjectKeys& object_;
  Intrinsics camera_;
  std::vector<int> points_;
};

}  // namespace rag6d
