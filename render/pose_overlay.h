#pragma once
// Pose overlays for people to look at: the visible contour of each instance drawn over an image.
// The instances are rendered together, so contours follow their mutual occlusion.
#include <opencv2/core.hpp>
#include <vector>

#include "render/renderer.h"

namespace rag6d {

// Draws into `image` (BGR, the camera's size) each instance's contour in colours[i % size], with its
// object id at the projected model origin. Returns the visible pixel count of each instance.
std::vector<int> draw_pose_contours(cv::Mat& image, Renderer& renderer, const Intrinsics& camera,
                                    const std::vector<RenderInstance>& instances,
                                    const std::vector<cv::Scalar>& colours, int thickness = 2);

// The overlay of estimates against the ground truth (rag6d infer, rag6d report): the GT contours
// thin in blue, the estimates' thick in green on top.
void draw_estimates_over_truth(cv::Mat& image, Renderer& renderer, const Intrinsics& camera,
                               const std::vector<RenderInstance>& truth, const std::vector<RenderInstance>& estimates);

}  // namespace rag6d
