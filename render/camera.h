#pragma once
// The geometric conventions of rag6d, stated once (as OpenCV and the BOP toolkit):
// - A pose maps model to camera coordinates: x_cam = R * x_model + t. R is stored row-major in files,
//   t and all model coordinates are in millimetres.
// - The camera looks along +z, x right, y down. K = [fx 0 cx; 0 fy cy; 0 0 1].
// - Pixel centres are at integer coordinates: pixel (u, v) covers [u - 0.5, u + 0.5] x [v - 0.5, v + 0.5].
// Conversions to other conventions (OpenGL clip space, normalised coordinates) happen at the edges.
#include <Eigen/Core>

namespace rag6d {

struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;

  Eigen::Matrix3d K() const {
    Eigen::Matrix3d k;
    k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    return k;
  }
  static Intrinsics from_K(const Eigen::Matrix3d& k, int width, int height) {
    return {k(0, 0), k(1, 1), k(0, 2), k(1, 2), width, height};
  }
  // Pixel position of a camera-frame point (z > 0).
  Eigen::Vector2d project(const Eigen::Vector3d& p) const { return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy}; }
};

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return R * x + t; }
  Pose inverse() const { return {R.transpose(), -(R.transpose() * t)}; }
  Pose operator*(const Pose& o) const { return {R * o.R, R * o.t + t}; }
};

}  // namespace rag6d
