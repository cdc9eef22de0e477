#pragma once
// Where the time of `rag6d infer` goes, object by object (one target instance in its box): the
// stages of its estimate, and the median and 90th percentile of each over the run's objects.
#include <string>
#include <vector>

#include "pose/estimate_pose.h"

namespace rag6d {

struct ObjectTimings {
  double load_ms = 0;  // its share of reading the image, split evenly over the image's objects
  double crop_ms = 0;
  double forward_ms = 0;       // the network on the crop
  PoseEstimationTimings pose;  // with the rotation ensemble: summed over the four crops
  double depth_ms = 0;         // depth step and ICP (infer.depth)
  double total_ms = 0;         // wall time of the object, its share of the image load included
};

struct StageTiming {
  std::string stage;
  double median_ms = 0, p90_ms = 0;
};

// The q-quantile (0..1) of values, interpolating linearly between order statistics (numpy's
// default); 0 without values.
double quantile(std::vector<double> values, double q);

// One row per stage in pipeline order, the depth step only when `depth`; the last row is
// "per object", of total_ms.
std::vector<StageTiming> summarize_timings(const std::vector<ObjectTimings>& objects, bool depth);

// {"config", "checkpoint", "threads", "objects", "stages": [{"stage", "median_ms", "p90_ms"}, ...]}:
// the run config and checkpoint that produced the results (absolute paths: `rag6d report CSV` finds
// the run from them), then the timings; the last stage is "per object".
struct TimedRun {
  std::string config, checkpoint;
  int objects = 0, threads = 0;
};
std::string timings_json(const std::vector<StageTiming>& stages, const TimedRun& run);
// Where `rag6d infer --out CSV` writes it: CSV without .csv + "_timings.json".
std::string timings_path(const std::string& results_csv);

}  // namespace rag6d
