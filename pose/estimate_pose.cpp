#include "pose/estimate_pose.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "pose/correspondence_sampling.h"
#include "pose/hypothesis_scoring.h"

namespace rag6d {
namespace {

class Stopwatch {
 public:
  double lap_ms() {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

std::string describe(const HypothesisCounts& c) {
  return std::to_string(c.sampled) + " sampled: " + std::to_string(c.too_clustered) + " too clustered, " +
         std::to_string(c.unsolved) + " without P3P solution, " + std::to_string(c.depth_out_of_range) +
         " at implausible depth, " + std::to_string(c.facing_away) + " facing away";
}

}  // namespace

PoseEstimate estimate_pose(const QueryImage& query, const ObjectKeys& object, const Intrinsics& crop,
                           const PoseEstimationConfig& config) {
  validate_inputs(query, object, crop);
  PoseEstimate result;
  Stopwatch watch;
  const QueryImage reduced = config.down_sample > 1 ? down_sample(query, config.down_sample) : QueryImage{};
  const QueryImage& working = config.down_sample > 1 ? reduced : query;  // no copy at full resolution
  const Intrinsics camera = down_sample(crop, config.down_sample);
  const CorrespondenceDistribution distribution(working, object.keys, config.key_chunk);
  const std::vector<int> candidates = distribution.mask_pixels(config.min_mask_probability);
  result.candidate_pixels = int(candidates.size());
  result.timings.distribution_ms = watch.lap_ms();
  if (candidates.size() < 4) {
    result.reason = "only " + std::to_string(candidates.size()) +
                    " usable pixels with mask probability >= " + std::to_string(config.min_mask_probability) +
                    " (need 4)";
    return result;
  }

  const HypothesisConfig& h = config.hypotheses;
  const std::vector<Correspondence> drawn =
      sample_correspondences(distribution, candidates, 4 * h.count, h.alpha, h.seed);
  result.timings.sampling_ms = watch.lap_ms();
  const HypothesisSet hypotheses = solve_hypotheses(drawn, distribution.width(), object, camera, h);
  result.counts = hypotheses.counts;
  result.timings.p3p_ms = watch.lap_ms();
  if (hypotheses.poses.empty()) {
    result.reason = "no plausible hypothesis (" + describe(hypotheses.counts) + ")";
    return result;
  }

  const PoseScorer scorer(distribution, object, camera);
  const std::vector<double> scores = scorer.score_all(hypotheses.poses);
  const size_t best = std::max_element(scores.begin(), scores.end()) - scores.begin();
  result.timings.scoring_ms = watch.lap_ms();
  if (!std::isfinite(scores[best])) {
    result.reason = "no hypothesis projects onto a usable pixel";
    return result;
  }
  result.hypothesis = result.pose = hypotheses.poses[best];
  result.score = scores[best];

  if (config.refine) {
    result.refinement = refine_pose(distribution, object, camera, result.hypothesis, config.refinement);
    result.pose = result.refinement.pose;
    result.timings.refinement_ms = watch.lap_ms();
  }
  result.found = true;
  return result;
}

}  // namespace rag6d
