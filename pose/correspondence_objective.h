#pragma once
// The refinement objective: for a fixed set of surface points j, the mean of log P(k_j | x) read at
// the sub-pixel projection x of each point. Pixel values are truncated below at -ln M (a uniform
// guess): an outlier pixel, an unusable pixel or one outside the image then all count the same, so
// wrong matches cannot pull the pose and leaving the image never pays. Values between pixel centres
// are Catmull-Rom (bicubic) interpolated over the 4 x 4 neighbourhood: unlike bilinear
// interpolation, whose maxima sit on pixel centres, it is C1 and peaks between pixels, which the
// quasi-Newton optimiser and sub-pixel accuracy need.
//
// Each pixel value is a dot product over the embedding; the optimiser evaluates the same 4 x 4
// neighbourhoods tens of times while the points move by a few pixels, so values in a window around
// each point are kept once computed (the same numbers, computed once). Points are evaluated in
// parallel, in a fixed number of chunks so that the sum does not depend on the thread count.
#include <array>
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
  // Not safe to call concurrently: it fills the cache of pixel values.
  double evaluate(const Eigen::Matrix3Xd& camera_points, Eigen::Matrix3Xd* gradient) const;

 private:
  static constexpr int kWindow = 8;            // pixels per side of each point's cached window
  static constexpr int kChunks = 8;            // of points, summed in order
  static constexpr int kMinChunkPoints = 128;  // fewer points per chunk are not worth a thread
  struct PixelWindow {
    int u0 = 0, v0 = 0;  // top-left pixel
    bool placed = false;
    std::array<double, kWindow * kWindow> values;  // NaN: not computed yet
  };
  // The truncated log P(k | x) of the point's key at pixel (u, v), which must be in the point's window.
  double pixel_value(size_t j, int u, int v) const;

  const CorrespondenceDistribution& distribution_;
  const ObjectKeys& object_;
  Intrinsics camera_;
  std::vector<int> points_;
  double floor_;
  mutable std::vector<PixelWindow> windows_;
};

}  // namespace rag6d
