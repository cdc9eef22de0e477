#include "pose/hypotheses.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/parallel.h"
#include "pose/correspondence_sampling.h"
#include "pose/p3p.h"

namespace rag6d {
namespace {

// Hypotheses solved between checks for enough valid ones: 16 chunks of 64 on the pool.
constexpr int kRoundSize = 1024;

enum class Outcome { valid, too_clustered, unsolved, depth_out_of_range, facing_away };

struct Sample {
  Eigen::Vector2d pixel[4];
  Eigen::Vector3d point[4], normal[4];
};

double min_pairwise_distance(const Sample& s) {
  return std::min(
      {(s.pixel[0] - s.pixel[1]).norm(), (s.pixel[0] - s.pixel[2]).norm(), (s.pixel[1] - s.pixel[2]).norm()});
}

// The P3P solution (pose/p3p.h) that reprojects the 4th pair best, or false when P3P finds none.
bool best_p3p_pose(const Sample& s, const Intrinsics& camera, Pose& best) {
  Eigen::Vector3d rays[3];
  for (int i = 0; i < 3; ++i)
    rays[i] = Eigen::Vector3d((s.pixel[i].x() - camera.cx) / camera.fx, (s.pixel[i].y() - camera.cy) / camera.fy, 1)
                  .normalized();
  Pose solutions[4];
  const int count = solve_p3p(s.point, rays, solutions);
  double best_error = std::numeric_limits<double>::infinity();
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d x = solutions[i].apply(s.point[3]);
    if (!(x.z() > 0)) continue;
    const double error = (camera.project(x) - s.pixel[3]).squaredNorm();
    if (error < best_error) best_error = error, best = solutions[i];
  }
  return std::isfinite(best_error);
}

bool faces_camera(const Sample& s, const Pose& pose) {
  for (int i = 0; i < 4; ++i)
    if ((pose.R * s.normal[i]).dot(pose.apply(s.point[i])) > 0) return false;
  return true;
}

}  // namespace

HypothesisSet generate_hypotheses(const CorrespondenceDistribution& distribution,
                                  const std::vector<int>& candidate_pixels, const ObjectKeys& object,
                                  const Intrinsics& camera, const HypothesisConfig& config) {
  return solve_hypotheses(
      sample_correspondences(distribution, candidate_pixels, 4 * config.count, config.alpha, config.seed),
      distribution.width(), object, camera, config);
}

HypothesisSet solve_hypotheses(const std::vector<Correspondence>& drawn, int image_width, const ObjectKeys& object,
                               const Intrinsics& camera, const HypothesisConfig& config) {
  if (drawn.size() != 4 * size_t(config.count))
    throw std::invalid_argument("solve_hypotheses: " + std::to_string(drawn.size()) + " correspondences for " +
                                std::to_string(config.count) + " hypotheses (need 4 each)");
  const double crop_size = std::max(camera.width, camera.height);
  const double min_spread = config.min_spread * crop_size;
  const Eigen::Vector3d centre = object.centre();
  const double projected_diameter = camera.fx * object.diameter;  // divided by depth below

  std::vector<Pose> poses(config.count);
  std::vector<Outcome> outcomes(config.count);
  // One hypothesis per draw of four correspondences, solved independently (chunks of 64 on the pool).
  const auto solve = [&](int64_t h) {
    Sample s;
    for (int i = 0; i < 4; ++i) {
      const Correspondence& c = drawn[4 * h + i];
      s.pixel[i] = {double(c.pixel % image_width), double(c.pixel / image_width)};
      s.point[i] = object.points.col(c.key).cast<double>();
      s.normal[i] = object.normals.col(c.key).cast<double>();
    }
    Outcome& outcome = outcomes[h];
    if (min_pairwise_distance(s) < min_spread) {
      outcome = Outcome::too_clustered;
    } else if (!best_p3p_pose(s, camera, poses[h])) {
      outcome = Outcome::unsolved;
    } else {
      const double relative = projected_diameter / poses[h].apply(centre).z() / crop_size;
      if (!(relative >= config.min_projected_diameter && relative <= config.max_projected_diameter))
        outcome = Outcome::depth_out_of_range;
      else
        outcome = faces_camera(s, poses[h]) ? Outcome::valid : Outcome::facing_away;
    }
  };
  // In rounds of kRoundSize, stopping once max_kept are valid: only the first max_kept valid ones
  // (in draw order) are kept, so the hypotheses after them need not be solved.
  HypothesisSet set;
  for (int first = 0; first < config.count && int(set.poses.size()) < config.max_kept; first += kRoundSize) {
    const int last = std::min(config.count, first + kRoundSize);
    parallel_chunks(last - first, (last - first + 63) / 64, [&](int64_t, int64_t begin, int64_t end) {
      for (int64_t h = first + begin; h < first + end; ++h) solve(h);
    });
    set.counts.sampled = last;
    for (int h = first; h < last; ++h) {
      switch (outcomes[h]) {
        case Outcome::too_clustered:
          ++set.counts.too_clustered;
          break;
        case Outcome::unsolved:
          ++set.counts.unsolved;
          break;
        case Outcome::depth_out_of_range:
          ++set.counts.depth_out_of_range;
          break;
        case Outcome::facing_away:
          ++set.counts.facing_away;
          break;
        case Outcome::valid:
          ++set.counts.valid;
          if (int(set.poses.size()) < config.max_kept) set.poses.push_back(poses[h]);
          break;
      }
    }
  }
  return set;
}

}  // namespace rag6d
