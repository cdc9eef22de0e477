#pragma once
// `rag6d infer`: BOP results for a split's test targets. Each target instance is cropped around
// its box (the GT bbox_visib without detections — stated in the output — or the best-scoring
// BOP-22/23 detections of its object), the network gives query embeddings and mask logits, and
// the SurfEmb-style pose module (pose/estimate_pose.h) matches them against the object's keys at
// infer.surface_points area-uniform surface points, computed once per object. Optional: a
// four-rotation test-time ensemble (infer.rotation_ensemble) and the RGB-D depth step + ICP
// (infer.depth, infer.icp; pose/depth_refinement.h) on the split's depth images.
#include <map>
#include <string>
#include <vector>

#include "pose/estimate_pose.h"
#include "train/inference_timings.h"
#include "train/run_config.h"

namespace rag6d {

struct InferenceOptions {
  std::string checkpoint;
  std::string split = "test";
  std::string detections;  // BOP-22/23 JSON; empty = GT boxes
  std::string targets;     // default: <dataset>/test_targets_bop19.json
  std::string out;         // results CSV
  int max_images = 0;      // 0 = all target images
  int overlays = 0;        // pose overlays (estimates green, GT blue) of the first N images, in
                           // OUT_overlays/ next to the CSV: written whole when the run completes
};

struct InferenceReport {
  int images = 0, instances = 0, found = 0;
  std::map<std::string, int> not_found;      // instances without a pose, by the pose module's reason
  std::map<std::string, int> depth_skipped;  // poses the depth step left alone (infer.depth), by reason
  double seconds = 0;
  bool gt_boxes = true;
  std::vector<std::string> overlay_files;
  std::vector<ObjectTimings> object_timings;  // one per target instance, in order
  std::vector<StageTiming> stage_timings;     // median and p90 per stage; the last is "per object"
  std::string timings_file;                   // the same as JSON, beside the CSV: OUT_timings.json
};

InferenceReport run_inference(const LoadedConfig& config, const InferenceOptions& options);

// The pose module's settings of an infer section.
PoseEstimationConfig pose_config(const InferConfig& infer);

}  // namespace rag6d
