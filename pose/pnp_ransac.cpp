#include "pose/pnp_ransac.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <stdexcept>

namespace rag6d {

PnpRansacResult solve_pnp_ransac(const std::vector<Eigen::Vector2d>& pixels, const std::vector<Eigen::Vector3d>& points,
                                 const Intrinsics& camera, const PnpRansacConfig& config) {
  if (pixels.size() != points.size())
    throw std::invalid_argument("solve_pnp_ransac: " + std::to_string(pixels.size()) + " pixels but " +
                                std::to_string(points.size()) + " points");
  if (!(camera.fx > 0 && camera.fy > 0)) throw std::invalid_argument("solve_pnp_ransac: invalid intrinsics");
  PnpRansacResult result;
  std::vector<cv::Point2d> image_points;
  std::vector<cv::Point3d> object_points;
  std::vector<int> source;  // input index of each finite correspondence
  for (size_t i = 0; i < pixels.size(); ++i) {
    if (!pixels[i].allFinite() || !points[i].allFinite()) continue;
    source.push_back(int(i));
    image_points.emplace_back(pixels[i].x(), pixels[i].y());
    object_points.emplace_back(points[i].x(), points[i].y(), points[i].z());
  }
  if (int(image_points.size()) < std::max(config.min_inliers, 4)) {
    result.reason = "only " + std::to_string(image_points.size()) + " finite correspondences";
    return result;
  }
  const cv::Matx33d K(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  const bool ok =
      cv::solvePnPRansac(object_points, image_points, K, cv::noArray(), rvec, tvec, false, config.iterations,
                         float(config.max_reprojection_error_px), config.confidence, inliers, cv::SOLVEPNP_AP3P);
  if (!ok || int(inliers.size()) < config.min_inliers) {
    result.reason =
        "RANSAC found " + std::to_string(inliers.size()) + " inliers, fewer than " + std::to_string(config.min_inliers);
    return result;
  }
  if (config.refine) {
    std::vector<cv::Point3d> inlier_points;
    std::vector<cv::Point2d> inlier_pixels;
    for (int i : inliers) inlier_points.push_back(object_points[i]), inlier_pixels.push_back(image_points[i]);
    cv::solvePnPRefineLM(inlier_points, inlier_pixels, K, cv::noArray(), rvec, tvec);
  }
  cv::Mat rotation;
  cv::Rodrigues(rvec, rotation);
  cv::cv2eigen(rotation, result.pose.R);
  cv::cv2eigen(tvec, result.pose.t);
  for (int i : inliers) result.inliers.push_back(source[i]);
  result.found = true;
  return result;
}

}  // namespace rag6d
