#pragma once
// The per-scene annotation files of a BOP split ({split}/{scene_id:06d}/): scene_camera.json,
// scene_gt.json and scene_gt_info.json, each a map from image id to its entries.
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "render/camera.h"

namespace rag6d::bop {

struct ImageCamera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // cam_K (row-major in the file)
  double depth_scale = 1;                           // depth png value * depth_scale = mm
  std::optional<Pose> world_to_camera;              // cam_R_w2c / cam_t_w2c when present
};

struct GtPose {
  int obj_id = 0;
  Pose pose;  // cam_R_m2c (row-major), cam_t_m2c (mm)
};

struct GtInfo {
  std::array<int, 4> bbox_obj{-1, -1, -1, -1};  // x, y, width, height; -1 when not visible at all
  std::array<int, 4> bbox_visib{-1, -1, -1, -1};
  int px_count_all = 0, px_count_valid = 0, px_count_visib = 0;
  double visib_fract = 0;
};

using SceneCamera = std::map<int, ImageCamera>;          // by im_id
using SceneGt = std::map<int, std::vector<GtPose>>;      // by im_id, in gt_id order
using SceneGtInfo = std::map<int, std::vector<GtInfo>>;  // by im_id, in gt_id order

SceneCamera read_scene_camera(const std::string& path);
SceneGt read_scene_gt(const std::string& path);
SceneGtInfo read_scene_gt_info(const std::string& path);

void write_scene_camera(const std::string& path, const SceneCamera& scene);
void write_scene_gt(const std::string& path, const SceneGt& scene);
void write_scene_gt_info(const std::string& path, const SceneGtInfo& scene);

// Helpers shared by the readers of poses: a 3x3 row-major rotation and a 3-vector.
Eigen::Matrix3d rotation_from_row_major(const std::vector<double>& values);
std::vector<double> rotation_to_row_major(const Eigen::Matrix3d& R);

}  // namespace rag6d::bop
