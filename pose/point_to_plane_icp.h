#pragma once
// Point-to-plane ICP of the rendered object against the sensor depth, with projective data
// association: at every iteration the object is rendered at the current pose and each confident
// mask pixel pairs the rendered surface point (normal from the rendered depth's neighbours) with the
// sensor point back-projected at the same pixel. The linearised problem (6x6) is solved about the
// pairs' centroid.
#include "pose/depth_renderer.h"

namespace rag6d {

struct IcpConfig {
  int max_iterations = 30;
  double max_distance_mm = 20;  // pairs farther apart are outliers (occluders, background)
  double min_update_mm = 0.01;  // converged when the update moves points by less than this
  float min_mask_probability = 0.5f;
  int min_correspondences = 10;
};

struct IcpResult {
  Pose pose;
  int iterations = 0;
  int correspondences = 0;  // pairs used in the last iteration
  double rms_mm = 0;        // point-to-plane RMS of the last iteration, before its update
  bool converged = false;
};

// sensor_depth: CV_32F mm (0 = no reading); mask_probability: CV_32F; both at the camera's size.
IcpResult point_to_plane_icp(const Pose& start, const cv::Mat& sensor_depth, const cv::Mat& mask_probability,
                             const Intrinsics& camera, const DepthRenderer& render, const IcpConfig& config = {});

}  // namespace rag6d
