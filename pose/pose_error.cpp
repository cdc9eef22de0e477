#include "pose/pose_error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace rag6d {

namespace {

void require_points(const Eigen::Matrix3Xd& points, const char* what) {
  if (points.cols() == 0) throw std::invalid_argument(std::string(what) + ": the model has no points");
}

// The symmetric copy of the ground truth: gt * S.
Pose symmetric_gt(const Pose& gt, const Pose& sym) { return {gt.R * sym.R, gt.R * sym.t + gt.t}; }

// Projection with P = K [R | t] applied to homogeneous points, as the toolkit's misc.project_pts.
Eigen::Matrix2Xd project_points(const Eigen::Matrix3d& K, const Pose& pose, const Eigen::Matrix3Xd& points) {
  Eigen::Matrix<double, 3, 4> P;
  P.leftCols<3>() = K * pose.R;
  P.col(3) = K * pose.t;
  Eigen::Matrix3Xd h = (P.leftCols<3>() * points).colwise() + P.col(3);
  Eigen::Matrix2Xd out(2, points.cols());
  for (Eigen::Index i = 0; i < points.cols(); ++i) out.col(i) = h.col(i).head<2>() / h(2, i);
  return out;
}

}  // namespace

Eigen::Matrix3Xd transform_points(const Pose& pose, const Eigen::Matrix3Xd& points) {
  return (pose.R * points).colwise() + pose.t;
}

double mssd(const Pose& est, const Pose& gt, const Eigen::Matrix3Xd& points, const std::vector<Pose>& symmetries) {
  require_points(points, "mssd");
  if (symmetries.empty()) throw std::invalid_argument("mssd: no symmetry transformations (the identity is required)");
  const Eigen::Matrix3Xd p_est = transform_points(est, points);
  double best = std::numeric_limits<double>::infinity();
  for (const Pose& sym : symmetries) {
    const Eigen::Matrix3Xd p_gt = transform_points(symmetric_gt(gt, sym), points);
    best = std::min(best, (p_est - p_gt).colwise().norm().maxCoeff());
  }
  return best;
}

double mspd(const Pose& est, const Pose& gt, const Eigen::Matrix3d& K, const Eigen::Matrix3Xd& points,
            const std::vector<Pose>& symmetries) {
  require_points(points, "mspd");
  if (symmetries.empty()) throw std::invalid_argument("mspd: no symmetry transformations (the identity is required)");
  const Eigen::Matrix2Xd q_est = project_points(K, est, points);
  double best = std::numeric_limits<double>::infinity();
  for (const Pose& sym : symmetries) {
    const Eigen::Matrix2Xd q_gt = project_points(K, symmetric_gt(gt, sym), points);
    best = std::min(best, (q_est - q_gt).colwise().norm().maxCoeff());
  }
  return best;
}

double add(const Pose& est, const Pose& gt, const Eigen::Matrix3Xd& points) {
  require_points(points, "add");
  return (transform_points(est, points) - transform_points(gt, points)).colwise().norm().mean();
}

double adds(const Pose& est, const Pose& gt, const Eigen::Matrix3Xd& points) {
  require_points(points, "adds");
  const Eigen::Matrix3Xd p_est = transform_points(est, points);
  const Eigen::Matrix3Xd p_gt = transform_points(gt, points);
  // Exact nearest neighbours by a sweep along x: candidates are visited outwards from the query's x
  // and the sweep stops once the x gap alone exceeds the best distance found.
  std::vector<Eigen::Index> order(p_est.cols());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return p_est(0, a) < p_est(0, b); });
  std::vector<double> xs(order.size());
  for (size_t i = 0; i < order.size(); ++i) xs[i] = p_est(0, order[i]);

  double sum = 0;
  for (Eigen::Index q = 0; q < p_gt.cols(); ++q) {
    const Eigen::Vector3d query = p_gt.col(q);
    const auto start = std::lower_bound(xs.begin(), xs.end(), query.x()) - xs.begin();
    double best2 = std::numeric_limits<double>::infinity();
    for (auto i = start; i < static_cast<std::ptrdiff_t>(xs.size()); ++i) {
      const double dx = xs[i] - query.x();
      if (dx * dx >= best2) break;
      best2 = std::min(best2, (p_est.col(order[i]) - query).squaredNorm());
    }
    for (auto i = start - 1; i >= 0; --i) {
      const double dx = query.x() - xs[i];
      if (dx * dx >= best2) break;
      best2 = std::min(best2, (p_est.col(order[i]) - query).squaredNorm());
    }
    sum += std::sqrt(best2);
  }
  return sum / static_cast<double>(p_gt.cols());
}

}  // namespace rag6d
