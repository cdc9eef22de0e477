#pragma once
// A square crop of an image, possibly rotated in-plane, expressed exactly as a virtual camera.
//
// The maths. Rotating a camera about its centre by R maps its pixels by the homography K' R K^-1. For a
// rotation about the optical axis, R_z(a) = [c -s 0; s c 0; 0 0 1], the third row of K' R_z K^-1 is
// (0, 0, 1): the map is affine, one cv::warpAffine of the image. The crop camera is therefore
//   x_crop_camera = R_z(a) x_camera  (pose in the crop: R' = R_z R, t' = R_z t),
//   K' = [k fx, 0, cx'; 0, k fy, cy'; 0 0 1]  (no skew, k = size / side),
// and crop pixel = A * image pixel with A = K' R_z K^-1. The principal point (cx', cy') is chosen so that
// A maps the window centre c to the crop centre ((size - 1) / 2, pixel centres at integers):
//   e = R_z K^-1 (c, 1)   (a ray with e_z = 1),   cx' = (size - 1) / 2 - k fx e_x,   cy' likewise.
// Projecting any 3D point with (K', R_z pose) gives exactly A applied to its pixel with (K, pose), so
// renders in the crop camera (object coordinates, masks) line up with the warped image. The rotation of
// the camera is about its principal axis; that the content turns about the crop centre comes from the
// free principal point, not from an approximation.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "render/camera.h"

namespace rag6d {

struct CropWindow {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // image pixel that becomes the crop centre
  double side = 1;                                   // image pixels across the crop
  double angle = 0;                                  // a of R_z(a), radians: rotation of the crop camera
};

struct CropCamera {
  Intrinsics intrinsics;                                        // K' and the crop size (square)
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();       // R_z(a): crop camera frame from camera frame
  Eigen::Matrix3d image_to_crop = Eigen::Matrix3d::Identity();  // A: image pixel -> crop pixel (affine)

  Pose to_crop(const Pose& model_to_camera) const {
    return {rotation * model_to_camera.R, rotation * model_to_camera.t};
  }
  Pose to_image(const Pose& model_to_crop) const {
    return {rotation.transpose() * model_to_crop.R, rotation.transpose() * model_to_crop.t};
  }
  Eigen::Vector2d crop_pixel(const Eigen::Vector2d& image_pixel) const {
    return (image_to_crop * image_pixel.homogeneous()).hnormalized();
  }
};

// The virtual camera of a size x size crop of an image taken with `camera`.
CropCamera crop_camera(const Intrinsics& camera, const CropWindow& window, int size);

// The crop of an image (any type and channel count): cv::INTER_LINEAR for colour, cv::INTER_NEAREST for
// masks and labels; zero outside the image.
cv::Mat warp_to_crop(const cv::Mat& image, const CropCamera& crop, int interpolation);

// The network's view of a crop: an 8-bit BGR image (cv::imread) warped bilinearly, as CV_32FC3 RGB in [0, 1].
cv::Mat crop_rgb(const cv::Mat& bgr, const CropCamera& crop);

}  // namespace rag6d
