#include "pose/vsd.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rag6d {

namespace {

cv::Mat as_float32(const cv::Mat& depth) {
  if (depth.empty() || depth.channels() != 1)
    throw std::invalid_argument("depth_to_distance: a depth image must be non-empty and single-channel");
  cv::Mat out;
  depth.convertTo(out, CV_32F);
  return out;
}

// BOP19 visibility on distance images: where the model is rendered and is not more than delta
// behind the scene, or the scene has no measurement. The difference is taken in float32, as the
// toolkit does.
cv::Mat visible_surface(const cv::Mat& dist_model, const cv::Mat& dist_test, double delta) {
  cv::Mat mask(dist_model.size(), CV_8U);
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      const float m = static_cast<float>(dist_model.at<double>(y, x)), t = static_cast<float>(dist_test.at<double>(y, x));
      mask.at<uint8_t>(y, x) = (m > 0 && (static_cast<double>(m - t) <= delta || t == 0)) ? 255 : 0;
    }
  return mask;
}

void require_same_size(const cv::Mat& a, const cv::Mat& b, const char* what) {
  if (a.size() != b.size())
    throw std::invalid_argument(std::string(what) + ": the rendered depth (" + std::to_string(a.cols) + "x" +
                                std::to_string(a.rows) + ") must have the test depth's size " + std::to_string(b.cols) +
                                "x" + std::to_string(b.rows));
}

}  // namespace

cv::Mat depth_to_distance(const cv::Mat& depth, const Intrinsics& intrinsics) {
  const cv::Mat d = as_float32(depth);
  cv::Mat dist(d.size(), CV_64F);
  for (int y = 0; y < d.rows; ++y) {
    const double ry = (y - intrinsics.cy) / intrinsics.fy;
    for (int x = 0; x < d.cols; ++x) {
      const double rx = (x - intrinsics.cx) / intrinsics.fx;
      const double z = d.at<float>(y, x);
      dist.at<double>(y, x) = std::sqrt((rx * z) * (rx * z) + (ry * z) * (ry * z) + z * z);
    }
  }
  return dist;
}

cv::Mat visibility_mask(const cv::Mat& depth_model, const cv::Mat& depth_test, const Intrinsics& intrinsics,
                        double delta) {
  require_same_size(depth_model, depth_test, "visibility_mask");
  return visible_surface(depth_to_distance(depth_model, intrinsics), depth_to_distance(depth_test, intrinsics), delta);
}

std::vector<double> vsd(const cv::Mat& depth_est, const cv::Mat& depth_gt, const cv::Mat& depth_test,
                        const Intrinsics& intrinsics, double delta, const std::vector<double>& taus,
                        double diameter) {
  require_same_size(depth_est, depth_test, "vsd");
  require_same_size(depth_gt, depth_test, "vsd");
  const cv::Mat dist_est = depth_to_distance(depth_est, intrinsics), dist_gt = depth_to_distance(depth_gt, intrinsics),
                dist_test = depth_to_distance(depth_test, intrinsics);
  const cv::Mat visib_gt = visible_surface(dist_gt, dist_test, delta);
  // The estimate is also visible wherever the GT is (Hodan et al. ECCVW'16, eq. 14).
  const cv::Mat visib_est = visible_surface(dist_est, dist_test, delta) | (visib_gt & (dist_est > 0));

  long long union_count = 0, inter_count = 0;
  std::vector<double> inter_dists;
  for (int y = 0; y < dist_test.rows; ++y)
    for (int x = 0; x < dist_test.cols; ++x) {
      const bool g = visib_gt.at<uint8_t>(y, x) != 0, e = visib_est.at<uint8_t>(y, x) != 0;
      if (!g && !e) continue;
      ++union_count;
      if (g && e) {
        ++inter_count;
        double d = std::abs(dist_gt.at<double>(y, x) - dist_est.at<double>(y, x));
        if (diameter > 0) d /= diameter;
        inter_dists.push_back(d);
      }
    }

  std::vector<double> errors(taus.size(), 1.0);
  if (union_count == 0) return errors;
  const long long complement = union_count - inter_count;
  for (size_t i = 0; i < taus.size(); ++i) {
    long long costs = 0;
    for (double d : inter_dists) costs += d >= taus[i];
    errors[i] = static_cast<double>(costs + complement) / static_cast<double>(union_count);
  }
  return errors;
}

bool sphere_projections_overlap(double radius, const Eigen::Vector3d& c1, const Eigen::Vector3d& c2) {
  if (c1.z() == 0 || c2.z() == 0) return false;
  const Eigen::Vector2d p1 = c1.head<2>() / c1.z(), p2 = c2.head<2>() / c2.z();
  return (p1 - p2).norm() < radius * (1.0 / c1.z() + 1.0 / c2.z());
}

std::vector<double> vsd(const Pose& est, const Pose& gt, const cv::Mat& depth_test, const Intrinsics& intrinsics,
                        double delta, const std::vector<double>& taus, double diameter,
                        const DepthRenderer& render_depth) {
  if (!(diameter > 0)) throw std::invalid_argument("vsd: the object diameter must be > 0");
  if (!sphere_projections_overlap(0.5 * diameter, est.t, gt.t)) return std::vector<double>(taus.size(), 1.0);
  return vsd(render_depth(est), render_depth(gt), depth_test, intrinsics, delta, taus, diameter);
}

}  // namespace rag6d
