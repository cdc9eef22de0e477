#include "render/pose_overlay.h"

#include <opencv2/imgproc.hpp>

#include <string>

namespace rag6d {

std::vector<int> draw_pose_contours(cv::Mat& image, Renderer& renderer, const Intrinsics& camera,
                                    const std::vector<RenderInstance>& instances,
                                    const std::vector<cv::Scalar>& colours, int thickness) {
  RenderOptions options;  // only the labels
  options.rgb = false;
  options.depth = false;
  const RenderOutput out = renderer.render(camera, instances, options);
  std::vector<int> visible;
  for (size_t i = 0; i < instances.size(); ++i) {
    const cv::Mat mask = out.mask(static_cast<int>(i));
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    const cv::Scalar colour = colours[i % colours.size()];
    cv::drawContours(image, contours, -1, colour, thickness, cv::LINE_AA);
    const Eigen::Vector3d& t = instances[i].pose.t;
    if (t.z() > 0) {
      const Eigen::Vector2d origin = camera.project(t);
      cv::putText(image, std::to_string(instances[i].object_id), cv::Point(int(origin.x()) - 6, int(origin.y()) + 6),
                  cv::FONT_HERSHEY_SIMPLEX, 0.6, colour, 2, cv::LINE_AA);
    }
    visible.push_back(cv::countNonZero(mask));
  }
  return visible;
}

void draw_estimates_over_truth(cv::Mat& image, Renderer& renderer, const Intrinsics& camera,
                               const std::vector<RenderInstance>& truth, const std::vector<RenderInstance>& estimates) {
  if (!truth.empty()) draw_pose_contours(image, renderer, camera, truth, {cv::Scalar(255, 120, 0)}, 1);
  if (!estimates.empty()) draw_pose_contours(image, renderer, camera, estimates, {cv::Scalar(0, 220, 0)}, 2);
}

}  // namespace rag6d
