#pragma once
// How the depth stages see the object: a callback that renders its depth under a pose (mm, CV_32F,
// 0 where the object is absent) at the sensor's size and intrinsics. Any renderer fits (the OSMesa
// renderer in render/, a ray caster in tests), so pose/ does not depend on one.
#include <functional>
#include <opencv2/core.hpp>
#include <string>

#include "render/camera.h"

namespace rag6d {

using DepthRenderer = std::function<cv::Mat(const Pose& pose)>;

// Throws std::invalid_argument unless `image` is CV_32F of the camera's size; `what` names it.
void check_depth_like(const cv::Mat& image, const Intrinsics& camera, const std::string& what);

// The camera-frame point seen at pixel (u, v) at depth z (mm).
inline Eigen::Vector3d back_project(const Intrinsics& camera, int u, int v, double z) {
  return {(u - camera.cx) / camera.fx * z, (v - camera.cy) / camera.fy * z, z};
}

}  // namespace rag6d
