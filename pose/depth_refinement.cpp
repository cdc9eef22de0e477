#include "pose/depth_refinement.h"

#include <algorithm>
#include <vector>

namespace rag6d {

std::optional<double> median_depth_offset(const cv::Mat& sensor_depth, const cv::Mat& rendered_depth,
                                          const cv::Mat& mask_probability, float min_probability, int min_pixels) {
  std::vector<std::pair<float, float>> offsets;  // (offset, weight)
  double total = 0;
  for (int v = 0; v < sensor_depth.rows; ++v)
    for (int u = 0; u < sensor_depth.cols; ++u) {
      const float s = sensor_depth.at<float>(v, u), r = rendered_depth.at<float>(v, u);
      const float w = mask_probability.at<float>(v, u);
      if (!(s > 0 && r > 0 && w >= min_probability)) continue;
      offsets.emplace_back(s - r, w);
      total += w;
    }
  if (int(offsets.size()) < std::max(min_pixels, 1) || !(total > 0)) return std::nullopt;
  std::sort(offsets.begin(), offsets.end());
  double below = 0;
  for (const auto& [offset, weight] : offsets)
    if ((below += weight) >= 0.5 * total) return offset;
  return offsets.back().first;
}

Pose move_along_viewing_ray(const Pose& pose, double depth_offset) {
  return {pose.R, pose.t * ((pose.t.z() + depth_offset) / pose.t.z())};
}

DepthRefinementResult refine_with_depth(const Pose& pose, const cv::Mat& sensor_depth, const cv::Mat& mask_probability,
                                        const Intrinsics& camera, const DepthRenderer& render,
                                        const DepthRefinementConfig& config) {
  check_depth_like(sensor_depth, camera, "sensor depth");
  check_depth_like(mask_probability, camera, "mask probability");
  DepthRefinementResult result;
  result.before = result.after_depth_step = result.after = pose;
  if (!(pose.t.z() > 0)) {
    result.reason = "the pose puts the model origin behind the camera";
    return result;
  }
  const cv::Mat rendered = render(pose);
  check_depth_like(rendered, camera, "rendered depth");
  const std::optional<double> offset =
      median_depth_offset(sensor_depth, rendered, mask_probability, config.min_mask_probability, config.min_pixels);
  if (!offset) {
    result.reason =
        "fewer than " + std::to_string(config.min_pixels) + " mask pixels have both sensor and rendered depth";
    return result;
  }
  result.depth_offset_mm = *offset;
  result.after_depth_step = result.after = move_along_viewing_ray(pose, *offset);
  result.refined = true;
  if (config.icp) {
    result.icp =
        point_to_plane_icp(result.after_depth_step, sensor_depth, mask_probability, camera, render, config.icp_config);
    result.after = result.icp.pose;
  }
  return result;
}

}  // namespace rag6d
