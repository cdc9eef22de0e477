#pragma once
// Pose refinement (SurfEmb): maximise the correspondence objective (correspondence_objective.h)
// over the 6 pose parameters with L-BFGS and analytic gradients. The points are those visible at
// the start of each round (z-buffer); each round re-selects them at the refined pose.
//
// Parameters: x_cam = exp(w) (R0 p + t0 - c) + c + d, rotating about the object centre c in camera
// coordinates so rotation and translation decouple. All six are scaled to the image motion they
// cause in pixels (w by radius * fx / z, sideways d by fx / z, depth by radius * fx / z^2), which
// makes the problem well conditioned.
#include <string>

#include "pose/correspondence_distribution.h"
#include "pose/lbfgs.h"

namespace rag6d {

struct RefinementConfig {
  int rounds = 4;                                 // re-selections of the visible points
  LbfgsConfig optimiser{50, 8, 1e-6, 1e-9, 1.0};  // first step: 1 pixel
};

struct RefinementResult {
  Pose pose;
  double objective_before = 0, objective_after = 0;  // mean log P(k | x) of the first / last round
  int iterations = 0;
  std::string stop_reason;  // of the last round; "no visible points" when nothing projects into the crop
};

// `camera` is at the distribution's resolution.
RefinementResult refine_pose(const CorrespondenceDistribution& distribution, const ObjectKeys& object,
                             const Intrinsics& camera, const Pose& start, const RefinementConfig& config = {});

}  // namespace rag6d
