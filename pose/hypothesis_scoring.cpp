#include "pose/hypothesis_scoring.h"

#include <cmath>
#include <limits>

#include "core/parallel.h"

namespace rag6d {

PoseScorer::PoseScorer(const CorrespondenceDistribution& distribution, const ObjectKeys& object,
                       const Intrinsics& camera)
    : distribution_(distribution), object_(object), camera_(camera), log_m_(std::log(double(object.size()))) {
  const int n = distribution.width() * distribution.height();
  inside_gain_.assign(n, 0.0f);
  for (int p = 0; p < n; ++p) {
    if (!distribution.usable(p)) continue;
    const float outside = distribution.silhouette_log_prob(p, false);
    outside_sum_ += outside;
    inside_gain_[p] = distribution.silhouette_log_prob(p, true) - outside;
    ++usable_count_;
  }
}

double PoseScorer::score(const Pose& pose, PointZBuffer& scratch) const {
  project_surface_points(object_, pose, camera_, scratch);
  fill_single_pixel_holes(scratch);
  double mask_sum = outside_sum_, correspondence_sum = 0;
  int covered = 0;
  for (size_t p = 0; p < scratch.point.size(); ++p) {
    const int j = scratch.point[p];
    if (j < 0 || !distribution_.usable(int(p))) continue;
    mask_sum += inside_gain_[p];
    correspondence_sum += distribution_.log_prob(int(p), j);
    ++covered;
  }
  if (covered == 0) return -std::numeric_limits<double>::infinity();
  return mask_sum / (usable_count_ * std::log(2.0)) + correspondence_sum / (covered * log_m_);
}

std::vector<double> PoseScorer::score_all(const std::vector<Pose>& poses) const {
  std::vector<double> scores(poses.size());
  std::vector<PointZBuffer> scratch(num_threads());  // one per thread of the pool
  const int64_t n = static_cast<int64_t>(poses.size());
  parallel_chunks(n, (n + 15) / 16, [&](int64_t, int64_t begin, int64_t end) {
    PointZBuffer& buffer = scratch[worker_index()];
    for (int64_t i = begin; i < end; ++i) scores[i] = score(poses[i], buffer);
  });
  return scores;
}

}  // namespace rag6d
