#pragma once
// The training instances of a BOP split: every annotated (scene, image, gt) whose object is selected
// and visible enough (scene_gt_info.json), with the reasons the others were skipped, for the log.
#include <array>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "bop/bop_dataset.h"
#include "render/camera.h"

namespace rag6d {

struct TrainingInstance {
  int scene_id = 0, im_id = 0, gt_id = 0, obj_id = 0;
  Pose pose;                                        // model to camera (cam_R_m2c, cam_t_m2c)
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // the image's cam_K
  std::array<int, 4> bbox_visib{-1, -1, -1, -1};    // x, y, w, h (BOP: w = x_max - x_min)
};

// Why instances were left out; each instance counts under the first reason that applies, in this order.
struct SkipCounts {
  long not_selected = 0;    // the object is not in the config's obj_ids
  long unknown_object = 0;  // no model for the object
  long empty_mask = 0;      // nothing visible, or the visible box lies outside the image
  long low_visibility = 0;  // visib_fract < min_visib_fract
  long too_few_pixels = 0;  // px_count_visib < min_px_count_visib
  long total() const { return not_selected + unknown_object + empty_mask + low_visibility + too_few_pixels; }
};

struct InstanceIndex {
  std::vector<TrainingInstance> instances;  // by scene, image, gt id
  SkipCounts skipped;
  int images = 0;  // images with at least one instance
};

struct InstanceFilter {
  std::set<int> selected_objects;  // empty: every object with a model
  std::set<int> known_objects;     // the objects that have a model
  double min_visib_fract = 0.1;
  int min_px_count_visib = 1024;
  std::optional<std::array<int, 2>> image_size;  // width, height (camera.json): boxes outside are skipped
};

// Reads scene_gt.json, scene_gt_info.json and scene_camera.json of every scene of the split. Throws
// (naming the file) when one is missing or malformed, or when gt and gt_info disagree.
InstanceIndex build_instance_index(const bop::BopDataset& dataset, const std::string& split,
                                   const InstanceFilter& filter);

// "12034 instances in 2500 images; skipped 310: 120 other objects, ..." for the log.
std::string describe(const InstanceIndex& index);

// Holds out `validation_images` whole images (so no image contributes to both), drawn with `seed`.
struct InstanceSplit {
  std::vector<TrainingInstance> train, validation;
};
InstanceSplit split_validation_images(const std::vector<TrainingInstance>& instances, int validation_images,
                                      uint64_t seed);

}  // namespace rag6d
