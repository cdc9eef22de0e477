#include "train/crop.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace rag6d {

CropCamera crop_camera(const Intrinsics& camera, const CropWindow& window, int size) {
  if (size < 1 || !(window.side > 0))
    throw std::invalid_argument("crop_camera: needs a positive size and side, got size " + std::to_string(size) +
                                ", side " + std::to_string(window.side));
  CropCamera crop;
  const double c = std::cos(window.angle), s = std::sin(window.angle);
  crop.rotation << c, -s, 0, s, c, 0, 0, 0, 1;
  const double k = size / window.side;
  const Eigen::Vector3d e = crop.rotation * camera.K().inverse() * window.center.homogeneous();
  const double middle = 0.5 * (size - 1);
  Intrinsics& i = crop.intrinsics;
  i.fx = k * camera.fx;
  i.fy = k * camera.fy;
  i.cx = middle - i.fx * e.x() / e.z();
  i.cy = middle - i.fy * e.y() / e.z();
  i.width = i.height = size;
  crop.image_to_crop = i.K() * crop.rotation * camera.K().inverse();
  return crop;
}

cv::Mat warp_to_crop(const cv::Mat& image, const CropCamera& crop, int interpolation) {
  cv::Matx23d a;
  for (int r = 0; r < 2; ++r)
    for (int col = 0; col < 3; ++col) a(r, col) = crop.image_to_crop(r, col);
  cv::Mat out;
  // OpenCV's pixel centres are at integers, as ours: A is used as is.
  cv::warpAffine(image, out, a, cv::Size(crop.intrinsics.width, crop.intrinsics.height), interpolation,
                 cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

cv::Mat crop_rgb(const cv::Mat& bgr, const CropCamera& crop) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("crop_rgb: expected an 8-bit BGR image");
  cv::Mat rgb;
  cv::cvtColor(warp_to_crop(bgr, crop, cv::INTER_LINEAR), rgb, cv::COLOR_BGR2RGB);
  rgb.convertTo(rgb, CV_32FC3, 1.0 / 255);
  return rgb;
}

}  // namespace rag6d
