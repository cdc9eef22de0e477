#include "pose/point_to_plane_icp.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <vector>

#include "pose/so3.h"

namespace rag6d {
namespace {

struct PlanePair {
  Eigen::Vector3d rendered, normal, sensor;
};

// Unit normal of the rendered surface at (u, v) from central differences, if all neighbours are on
// the same surface.
bool rendered_normal(const cv::Mat& depth, const Intrinsics& camera, int u, int v, double max_step,
                     Eigen::Vector3d& normal) {
  if (u < 1 || v < 1 || u + 1 >= depth.cols || v + 1 >= depth.rows) return false;
  const float z = depth.at<float>(v, u);
  const float zl = depth.at<float>(v, u - 1), zr = depth.at<float>(v, u + 1);
  const float zu = depth.at<float>(v - 1, u), zd = depth.at<float>(v + 1, u);
  for (float n : {zl, zr, zu, zd})
    if (!(n > 0) || std::abs(n - z) > max_step) return false;
  const Eigen::Vector3d dx = back_project(camera, u + 1, v, zr) - back_project(camera, u - 1, v, zl);
  const Eigen::Vector3d dy = back_project(camera, u, v + 1, zd) - back_project(camera, u, v - 1, zu);
  normal = dx.cross(dy);
  const double length = normal.norm();
  if (!(length > 0)) return false;
  normal /= length;
  return true;
}

std::vector<PlanePair> associate(const cv::Mat& rendered, const cv::Mat& sensor, const cv::Mat& mask,
                                 const Intrinsics& camera, const IcpConfig& config) {
  std::vector<PlanePair> pairs;
  for (int v = 0; v < rendered.rows; ++v)
    for (int u = 0; u < rendered.cols; ++u) {
      const float zr = rendered.at<float>(v, u), zs = sensor.at<float>(v, u);
      if (!(zr > 0 && zs > 0 && mask.at<float>(v, u) >= config.min_mask_probability)) continue;
      PlanePair pair{back_project(camera, u, v, zr), {}, back_project(camera, u, v, zs)};
      if ((pair.rendered - pair.sensor).norm() > config.max_distance_mm) continue;
      if (rendered_normal(rendered, camera, u, v, config.max_distance_mm, pair.normal)) pairs.push_back(pair);
    }
  return pairs;
}

}  // namespace

IcpResult point_to_plane_icp(const Pose& start, const cv::Mat& sensor_depth, const cv::Mat& mask_probability,
                             const Intrinsics& camera, const DepthRenderer& render, const IcpConfig& config) {
  check_depth_like(sensor_depth, camera, "sensor depth");
  check_depth_like(mask_probability, camera, "mask probability");
  IcpResult result;
  result.pose = start;
  for (; result.iterations < config.max_iterations; ++result.iterations) {
    const cv::Mat rendered = render(result.pose);
    check_depth_like(rendered, camera, "rendered depth");
    const std::vector<PlanePair> pairs = associate(rendered, sensor_depth, mask_probability, camera, config);
    result.correspondences = int(pairs.size());
    if (result.correspondences < config.min_correspondences) break;

    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const PlanePair& p : pairs) centroid += p.rendered;
    centroid /= double(pairs.size());
    // Residual (p - q) . n; moving p by w x (p - c) + d changes it by [(p - c) x n, n] . [w, d].
    Eigen::Matrix<double, 6, 6> JtJ = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> Jtr = Eigen::Matrix<double, 6, 1>::Zero();
    double squared = 0;
    for (const PlanePair& p : pairs) {
      Eigen::Matrix<double, 6, 1> J;
      J << (p.rendered - centroid).cross(p.normal), p.normal;
      const double r = (p.rendered - p.sensor).dot(p.normal);
      JtJ += J * J.transpose();
      Jtr += J * r;
      squared += r * r;
    }
    result.rms_mm = std::sqrt(squared / double(pairs.size()));
    const Eigen::Matrix<double, 6, 1> xi = -JtJ.ldlt().solve(Jtr);
    if (!xi.allFinite()) break;
    const Eigen::Matrix3d Rw = so3_exp(xi.head<3>());
    result.pose = {Rw * result.pose.R, Rw * (result.pose.t - centroid) + centroid + xi.tail<3>()};

    double radius = 0;
    for (const PlanePair& p : pairs) radius = std::max(radius, (p.rendered - centroid).norm());
    // Bounds how far the update moved any paired point.
    if (xi.tail<3>().norm() + xi.head<3>().norm() * radius < config.min_update_mm) {
      ++result.iterations;
      result.converged = true;
      break;
    }
  }
  return result;
}

}  // namespace rag6d
