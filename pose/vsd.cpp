#include "pose/vsd.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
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

// Distance from the camera centre of the point at depth z seen through the pixel whose normalised
// coordinates are (rx, ry) = ((x - cx) / fx, (y - cy) / fy), as misc.depth_im_to_dist_im_fast.
double distance_from_depth(double z, double rx, double ry) {
  return std::sqrt((rx * z) * (rx * z) + (ry * z) * (ry * z) + z * z);
}

// BOP19 visibility of a rendered pixel at distance `model` in a scene at distance `test`: rendered,
// and not more than delta behind the scene or the scene has no measurement. The difference is taken
// in float32, as the toolkit does.
bool visible(double model, double test, double delta) {
  const float m = static_cast<float>(model), t = static_cast<float>(test);
  return m > 0 && (static_cast<double>(m - t) <= delta || t == 0);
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
      dist.at<double>(y, x) = distance_from_depth(d.at<float>(y, x), rx, ry);
    }
  }
  return dist;
}

cv::Mat visibility_mask(const cv::Mat& depth_model, const cv::Mat& depth_test, const Intrinsics& intrinsics,
                        double delta) {
  require_same_size(depth_model, depth_test, "visibility_mask");
  const cv::Mat model = depth_to_distance(depth_model, intrinsics), test = depth_to_distance(depth_test, intrinsics);
  cv::Mat mask(model.size(), CV_8U);
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x)
      mask.at<uint8_t>(y, x) = visible(model.at<double>(y, x), test.at<double>(y, x), delta) ? 255 : 0;
  return mask;
}

std::vector<double> vsd(const cv::Mat& depth_est, const cv::Mat& depth_gt, const cv::Mat& depth_test,
                        const Intrinsics& intrinsics, double delta, const std::vector<double>& taus, double diameter) {
  require_same_size(depth_est, depth_test, "vsd");
  require_same_size(depth_gt, depth_test, "vsd");
  const cv::Mat est = as_float32(depth_est), gt = as_float32(depth_gt), test = as_float32(depth_test);
  // Both visibility masks lie inside the rendered pixels, so only their bounding box is visited.
  const cv::Rect roi = cv::boundingRect((est > 0) | (gt > 0));

  long long union_count = 0, inter_count = 0;
  std::vector<double> inter_dists;
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    const double ry = (y - intrinsics.cy) / intrinsics.fy;
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const double rx = (x - intrinsics.cx) / intrinsics.fx;
      const double d_est = distance_from_depth(est.at<float>(y, x), rx, ry),
                   d_gt = distance_from_depth(gt.at<float>(y, x), rx, ry),
                   d_test = distance_from_depth(test.at<float>(y, x), rx, ry);
      const bool visib_gt = visible(d_gt, d_test, delta);
      // The estimate is also visible wherever the GT is (Hodan et al. ECCVW'16, eq. 14).
      const bool visib_est = visible(d_est, d_test, delta) || (visib_gt && d_est > 0);
      if (!visib_gt && !visib_est) continue;
      ++union_count;
      if (visib_gt && visib_est) {
        ++inter_count;
        double d = std::abs(d_gt - d_est);
        if (diameter > 0) d /= diameter;
        inter_dists.push_back(d);
      }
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
