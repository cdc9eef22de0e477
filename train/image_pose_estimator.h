#pragma once
// Poses in images a program brings itself, box by box, with a trained checkpoint: the crop, the
// network and the pose module as `rag6d infer` runs them on RGB (with the four-rotation ensemble
// when the run config asks for it; the depth step stays with run_inference, which has the split's
// depth images). The Python module's rag6d.PoseEstimator is this class.
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pose/estimate_pose.h"
#include "train/crop_window.h"
#include "train/run_config.h"
#include "train/run_model.h"

namespace rag6d {

class ImagePoseEstimator {
 public:
  // Builds the run's network, loads the checkpoint (strictly) and computes the keys of every
  // object of the run once.
  ImagePoseEstimator(const LoadedConfig& config, const std::string& checkpoint);

  // `bgr` is 8-bit BGR (OpenCV's order), `K` its camera; the pose maps the model (mm) to that
  // camera. Throws naming the object when the run does not have it.
  PoseEstimate estimate(const cv::Mat& bgr, const Intrinsics& K, const CropBox& box, int obj_id);

  std::vector<int> object_ids() const;

 private:
  RunConfig config_;
  RunModel run_;
  std::map<int, ObjectKeys> keys_;
  PoseEstimationConfig pose_;
};

}  // namespace rag6d
