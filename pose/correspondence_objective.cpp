#include "pose/correspondence_objective.h"

#include <cmath>

namespace rag6d {

CorrespondenceObjective::CorrespondenceObjective(const CorrespondenceDistribution& distribution,
                                                 const ObjectKeys& object, const Intrinsics& camera,
                                                 std::vector<int> points)
    : distribution_(distribution), object_(object), camera_(camera), points_(std::move(points)) {}

double CorrespondenceObjective::evaluate(const Eigen::Matrix3Xd& camera_points, Eigen::Matrix3Xd* gradient) const {
  const double uniform = -std::log(double(object_.size()));
  const int width = distribution_.width(), height = distribution_.height();
  if (gradient) gradient->setZero(3, camera_points.cols());
  if (points_.empty()) return uniform;
  double sum = 0;
  for (size_t j = 0; j < points_.size(); ++j) {
    const Eigen::Vector3d x = camera_points.col(j);
    if (!(x.z() > 0)) {
      sum += uniform;
      continue;
    }
    const double u = camera_.fx * x.x() / x.z() + camera_.cx, v = camera_.fy * x.y() / x.z() + camera_.cy;
    const double u0 = std::floor(u), v0 = std::floor(v);
    if (!(u0 >= 0 && v0 >= 0 && u0 + 1 < width && v0 + 1 < height)) {
      sum += uniform;
      continue;
    }
    const int p00 = int(v0) * width + int(u0), p10 = p00 + 1, p01 = p00 + width, p11 = p01 + 1;
    if (!(distribution_.usable(p00) && distribution_.usable(p10) && distribution_.usable(p01) &&
          distribution_.usable(p11))) {
      sum += uniform;
      continue;
    }
    const int key = points_[j];
    const double g00 = distribution_.log_prob(p00, key), g10 = distribution_.log_prob(p10, key);
    const double g01 = distribution_.log_prob(p01, key), g11 = distribution_.log_prob(p11, key);
    const double a = u - u0, b = v - v0;
    sum += (1 - a) * (1 - b) * g00 + a * (1 - b) * g10 + (1 - a) * b * g01 + a * b * g11;
    if (!gradient) continue;
    const double d_u = (1 - b) * (g10 - g00) + b * (g11 - g01);
    const double d_v = (1 - a) * (g01 - g00) + a * (g11 - g10);
    const double iz = 1.0 / x.z();
    // Chain through the pinhole projection u = fx x / z + cx, v = fy y / z + cy.
    gradient->col(j) << d_u * camera_.fx * iz, d_v * camera_.fy * iz,
        -(d_u * camera_.fx * x.x() + d_v * camera_.fy * x.y()) * iz * iz;
  }
  if (gradient) *gradient /= double(points_.size());
  return sum / double(points_.size());
}

}  // namespace rag6d
