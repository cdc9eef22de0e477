#pragma once
// The refinement objective: for a fixed set of surface points j, the mean of log P(k_j | x) read at
// the sub-pixel projection x of each point. Pixel values are truncated below at -ln M (a uniform
// guess): an outlier pixel, an unusable pixel or one outside the image then all count the same, so
// wrong matches cannot pull the pose and leaving the image never pays. Values between pixel centres
// are Catmull-Rom (bicubic) interpolated over the 4 x 4 neighbourhood: unlike bilinear
// interpolation, whose maxima sit on pixel centres, it is C1 and peaks between pixels, which the
// quasi-Newton optimiser and sub-pixel accuracy need.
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
