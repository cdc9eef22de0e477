#include "pose/correspondence_objective.h"

#include <algorithm>
#include <cmath>

namespace rag6d {

CorrespondenceObjective::CorrespondenceObjective(const CorrespondenceDistribution& distribution,
                                                 const ObjectKeys& object, const Intrinsics& camera,
                                                 std::vector<int> points)
    : distribution_(distribution), object_(object), camera_(camera), points_(std::move(points)) {}

namespace {

// Catmull-Rom weights of the samples at -1, 0, 1, 2 for a position t in [0, 1), and their derivatives.
void catmull_rom(double t, double w[4], double dw[4]) {
  const double t2 = t * t, t3 = t2 * t;
  w[0] = 0.5 * (-t3 + 2 * t2 - t);
  w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
  w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
  w[3] = 0.5 * (t3 - t2);
  dw[0] = 0.5 * (-3 * t2 + 4 * t - 1);
  dw[1] = 0.5 * (9 * t2 - 10 * t);
  dw[2] = 0.5 * (-9 * t2 + 8 * t + 1);
  dw[3] = 0.5 * (3 * t2 - 2 * t);
}

}  // namespace

double CorrespondenceObjective::evaluate(const Eigen::Matrix3Xd& camera_points, Eigen::Matrix3Xd* gradient) const {
  const double floor = -std::log(double(object_.size()));
  const int width = distribution_.width(), height = distribution_.height();
  if (gradient) gradient->setZero(3, camera_points.cols());
  if (points_.empty()) return floor;
  const auto pixel_value = [&](int u, int v, int key) -> double {
    if (u < 0 || v < 0 || u >= width || v >= height) return floor;
    const int p = v * width + u;
    return distribution_.usable(p) ? std::max<double>(distribution_.log_prob(p, key), floor) : floor;
  };
  double sum = 0;
  for (size_t j = 0; j < points_.size(); ++j) {
    const Eigen::Vector3d x = camera_points.col(j);
    const double u = camera_.fx * x.x() / x.z() + camera_.cx, v = camera_.fy * x.y() / x.z() + camera_.cy;
    // Entirely outside (or behind): every sample is the floor, so is the value, with no gradient.
    if (!(x.z() > 0 && u > -2 && v > -2 && u < width + 1 && v < height + 1)) {
      sum += floor;
      continue;
    }
    const double u0 = std::floor(u), v0 = std::floor(v);
    double wu[4], dwu[4], wv[4], dwv[4];
    catmull_rom(u - u0, wu, dwu);
    catmull_rom(v - v0, wv, dwv);
    double value = 0, d_u = 0, d_v = 0;
    for (int b = 0; b < 4; ++b)
      for (int a = 0; a < 4; ++a) {
        const double g = pixel_value(int(u0) + a - 1, int(v0) + b - 1, points_[j]);
        value += wu[a] * wv[b] * g;
        d_u += dwu[a] * wv[b] * g;
        d_v += wu[a] * dwv[b] * g;
      }
    sum += value;
    if (!gradient) continue;
    const double iz = 1.0 / x.z();
    // Chain through the pinhole projection u = fx x / z + cx, v = fy y / z + cy.
    gradient->col(j) << d_u * camera_.fx * iz, d_v * camera_.fy * iz,
        -(d_u * camera_.fx * x.x() + d_v * camera_.fy * x.y()) * iz * iz;
  }
  if (gradient) *gradient /= double(points_.size());
  return sum / double(points_.size());
}

}  // namespace rag6d
