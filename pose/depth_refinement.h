#pragma once
// RGB-D refinement of an RGB pose: first move the object along the viewing ray by the weighted
// median of (sensor depth - rendered depth) over confident mask pixels (robust to occluders and
// background inside the mask), then optionally point-to-plane ICP (point_to_plane_icp.h).
#include <optional>
#include <string>

#include "pose/point_to_plane_icp.h"

namespace rag6d {

struct DepthRefinementConfig {
  float min_mask_probability = 0.5f;  // pixels used by the depth step (weights are the probabilities)
  int min_pixels = 10;                // fewer overlapping pixels: no depth step
  bool icp = true;
  IcpConfig icp_config;
};

struct DepthRefinementResult {
  bool refined = false;
  std::string reason;  // why not, when !refined
  Pose before, after_depth_step, after;
  double depth_offset_mm = 0;
  IcpResult icp;  // iterations = 0 when ICP is off
};

// Weighted median of sensor - rendered over pixels where both are > 0 and the mask probability is
// at least min_probability (weight = probability); nothing when fewer than min_pixels qualify.
std::optional<double> median_depth_offset(const cv::Mat& sensor_depth, const cv::Mat& rendered_depth,
                                          const cv::Mat& mask_probability, float min_probability, int min_pixels);

// Shifts the object by offset * t / t_z: every point's depth grows by `offset` while the model
// origin keeps its pixel.
Pose move_along_viewing_ray(const Pose& pose, double depth_offset);

DepthRefinementResult refine_with_depth(const Pose& pose, const cv::Mat& sensor_depth, const cv::Mat& mask_probability,
                                        const Intrinsics& camera, const DepthRenderer& render,
                                        const DepthRefinementConfig& config = {});

}  // namespace rag6d
