#pragma once
// Plain PnP-RANSAC from dense 2D-3D correspondences (OpenCV), for users who already have matches
// (e.g. the most likely key per pixel) rather than distributions.
#include <string>
#include <vector>

#include "render/camera.h"

namespace rag6d {

struct PnpRansacConfig {
  int iterations = 1000;
  double max_reprojection_error_px = 2.0;
  double confidence = 0.999;
  int min_inliers = 6;
  bool refine = true;  // Levenberg-Marquardt on the inliers after RANSAC
};

struct PnpRansacResult {
  bool found = false;
  std::string reason;  // why not, when !found
  Pose pose;
  std::vector<int> inliers;  // indices into the correspondences
};

// Throws std::invalid_argument when the lists differ in length or the intrinsics are invalid.
PnpRansacResult solve_pnp_ransac(const std::vector<Eigen::Vector2d>& pixels, const std::vector<Eigen::Vector3d>& points,
                                 const Intrinsics& camera, const PnpRansacConfig& config = {});

}  // namespace rag6d
