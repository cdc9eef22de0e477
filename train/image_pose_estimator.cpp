#include "train/image_pose_estimator.h"

#include <cmath>
#include <stdexcept>

#include "bop/bop_models_info.h"
#include "core/autograd.h"
#include "nn/batchnorm_folding.h"
#include "train/checkpoint.h"
#include "train/inference.h"
#include "train/inference_crop.h"
#include "train/knowledge_bases.h"
#include "train/object_models.h"
#include "train/pose_queries.h"

namespace rag6d {

ImagePoseEstimator::ImagePoseEstimator(const LoadedConfig& c, const std::string& checkpoint)
    : config_(c.config), run_(build_run_model(c)), pose_(pose_config(c.config.infer)) {
  load_checkpoint(checkpoint, *run_.model, nullptr);
  run_.model->eval();
  nn::fold_batchnorm(*run_.model);
  const std::vector<int> ids = run_object_ids(c);
  const std::map<int, ObjectModel> objects = load_object_models(run_models_dir(c), ids);
  const bop::ModelsInfo info = bop::read_models_info(run_models_dir(c) + "/models_info.json");
  for (int id : ids)
    keys_[id] = object_keys(*run_.model, id, objects.at(id), info.at(id).diameter, c.config.infer.surface_points);
}

std::vector<int> ImagePoseEstimator::object_ids() const {
  std::vector<int> ids;
  for (const auto& [id, keys] : keys_) ids.push_back(id);
  return ids;
}

PoseEstimate ImagePoseEstimator::estimate(const cv::Mat& bgr, const Intrinsics& K, const CropBox& box, int obj_id) {
  if (!keys_.count(obj_id))
    throw std::invalid_argument("obj_id " + std::to_string(obj_id) + " is not an object of this run");
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("the image must be 8-bit with 3 channels");
  PoseEstimate best;
  CropCamera best_camera;
  for (int r = 0; r < (config_.infer.rotation_ensemble ? 4 : 1); ++r) {
    const InferenceCrop crop = inference_crop(bgr, K, box, config_.dataset.crop_scale, config_.model.crop,
                                              config_.model.input_normalization, r * M_PI / 2);
    NetworkOutput out;
    {
      NoGradGuard no_grad;
      out = run_.model->forward(crop.image, {obj_id});
    }
    PoseEstimate e = estimate_pose(query_image(out), keys_.at(obj_id), crop.camera.intrinsics, pose_);
    if (r == 0 || (e.found && (!best.found || e.score > best.score))) {
      best = std::move(e);
      best_camera = crop.camera;
    }
  }
  if (best.found) {
    best.pose = best_camera.to_image(best.pose);
    best.hypothesis = best_camera.to_image(best.hypothesis);
  }
  return best;
}

}  // namespace rag6d
