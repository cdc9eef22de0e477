#include "pose/vsd.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rag6d {

namespace {

cv::Mat as_float32(const cv::Mat& depth, const char* name) {
  if (depth.empty() || depth.channels() != 1)
    throw std::invalid_argument(std::string("vsd: the ") + name + " depth must be a non-empty single-channel image");
  cv::Mat out;
  depth.convertTo(out, CV_32F);
  return out;
}

// BOP19 visibility: rendered where the model is, and not more than delta behind the scene (or the
// scene depth is missing). The difference is taken in float32, as the toolkit does.
bool visible(float d_model, float d_test, double delta) {
  return d_model > 0 && (static_cast<double>(d_model - d_test) <= delta || d_test == 0);
}

}  // namespace

cv::Mat depth_to_distance(const cv::Mat& depth, const Intrinsics& intrinsics) {
  const cv::Mat d = as_float32(depth, "input");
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

std::vector<double> vsd(const cv::Mat& depth_est, const cv::Mat& depth_gt, const cv::Mat& depth_test,
                        const Intrinsics& intrinsics, double delta, const std::vector<double>& taus,
                        double diameter) {
  const cv::Mat est = as_float32(depth_est, "estimate's"), gt = as_float32(depth_gt, "ground truth's"),
                test = as_float32(depth_test, "test");
  if (est.size() != test.size() || gt.size() != test.size())
    throw std::invalid_argument("vsd: the rendered depths (" + std::to_string(est.cols) + "x" + std::to_string(est.rows) +
                                ", " + std::to_string(gt.cols) + "x" + std::to_string(gt.rows) +
                                ") must have the test depth's size " + std::to_string(test.cols) + "x" +
                                std::to_string(test.rows));
  // Distances of the test depth are only compared through the depths themselves (visibility), so
  // only the two rendered depths need converting.
  const cv::Mat dist_est = depth_to_distance(est, intrinsics), dist_gt = depth_to_distance(gt, intrinsics);

  long long union_count = 0, inter_count = 0;
  std::vector<double> inter_dists;
  for (int y = 0; y < test.rows; ++y)
    for (int x = 0; x < test.cols; ++x) {
      const float t = test.at<float>(y, x), e = est.at<float>(y, x), g = gt.at<float>(y, x);
      const bool visib_gt = visible(g, t, delta);
      const bool visib_est = visible(e, t, delta) || (visib_gt && e > 0);
      if (!visib_gt && !visib_est) continue;
      ++union_count;
      if (visib_gt && visib_est) {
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
