#include "train/crop_window.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace rag6d {

namespace {

// The linear part of crop_camera's image-to-crop map at unit zoom: F R_z(a) F^-1 with F = diag(fx, fy)
// (a plain rotation when fx = fy).
Eigen::Matrix2d in_plane_map(const Intrinsics& camera, double angle) {
  Eigen::Matrix2d r;
  r << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  const Eigen::DiagonalMatrix<double, 2> f(camera.fx, camera.fy);
  return f * r * f.inverse();
}

}  // namespace

CropBox box_from_bop_bbox(const std::array<int, 4>& xywh) {
  const auto& [x, y, w, h] = xywh;
  return {{x + 0.5 * w, y + 0.5 * h}, w + 1.0, h + 1.0};
}

CropBox box_from_detection(const std::array<double, 4>& xywh) {
  const auto& [x, y, w, h] = xywh;
  return {{x + 0.5 * w - 0.5, y + 0.5 * h - 0.5}, w, h};
}

CropWindow box_crop_window(const CropBox& box, double crop_scale, double angle) {
  return {box.center, crop_scale * std::max(box.width, box.height), angle};
}

CropWindow mask_crop_window(const cv::Mat& mask, const Intrinsics& camera, double angle, double crop_scale) {
  std::vector<cv::Point> pixels;
  if (cv::countNonZero(mask) > 0) cv::findNonZero(mask, pixels);
  if (pixels.empty()) throw std::invalid_argument("mask_crop_window: the mask is empty");
  const Eigen::Matrix2d map = in_plane_map(camera, angle);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
  for (const cv::Point& p : pixels) {
    const Eigen::Vector2d q = map * Eigen::Vector2d(p.x, p.y);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  // Each pixel centre extends half a pixel to either side.
  const CropBox rotated{map.inverse() * (0.5 * (lo + hi)), hi.x() - lo.x() + 1, hi.y() - lo.y() + 1};
  return box_crop_window(rotated, crop_scale, angle);
}

CropWindow random_mask_crop_window(const cv::Mat& mask, const Intrinsics& camera, double crop_scale,
                                   const CropJitter& jitter, Generator& rng) {
  const double max_angle = jitter.max_angle_deg * M_PI / 180;
  CropWindow w = mask_crop_window(mask, camera, rng.uniform(-max_angle, max_angle), crop_scale);
  const double box_side = w.side / crop_scale;
  w.side *= rng.uniform(1 - jitter.zoom, 1 + jitter.zoom);
  // The offset is drawn in the rotated crop frame, so it is bounded by the margin around the mask box.
  const double reach = jitter.offset * std::max(0.0, 0.5 * (w.side - box_side));
  const Eigen::Vector2d offset(rng.uniform(-reach, reach), rng.uniform(-reach, reach));
  w.center += in_plane_map(camera, w.angle).inverse() * offset;
  return w;
}

}  // namespace rag6d
