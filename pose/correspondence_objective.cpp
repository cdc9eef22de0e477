#include "pose/correspondence_objective.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.h"

namespace rag6d {

CorrespondenceObjective::CorrespondenceObjective(const CorrespondenceDistribution& distribution,
                                                 const ObjectKeys& object, const Intrinsics& camera,
                                                 std::vector<int> points)
    : distribution_(distribution),
      object_(object),
      camera_(camera),
      points_(std::move(points)),
      floor_(-std::log(double(object.size()))),
      windows_(points_.size()) {}

double CorrespondenceObjective::pixel_value(size_t j, int u, int v) const {
  const int width = distribution_.width(), height = distribution_.height();
  if (u < 0 || v < 0 || u >= width || v >= height) return floor_;
  const int p = v * width + u;
  double& cached = windows_[j].values[(v - windows_[j].v0) * kWindow + (u - windows_[j].u0)];
  if (std::isnan(cached))
    cached = distribution_.usable(p) ? std::max<double>(distribution_.log_prob(p, points_[j]), floor_) : floor_;
  return cached;
}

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
  const int width = distribution_.width(), height = distribution_.height();
  if (gradient) gradient->setZero(3, camera_points.cols());
  if (points_.empty()) return floor_;
  // The value of point j; its gradient goes to gradient->col(j). Touches only window j.
  const auto point_value = [&](size_t j) {
    const Eigen::Vector3d x = camera_points.col(j);
    const double u = camera_.fx * x.x() / x.z() + camera_.cx, v = camera_.fy * x.y() / x.z() + camera_.cy;
    // Entirely outside (or behind): every sample is the floor, so is the value, with no gradient.
    if (!(x.z() > 0 && u > -2 && v > -2 && u < width + 1 && v < height + 1)) return floor_;
    const int u0 = int(std::floor(u)), v0 = int(std::floor(v));
    PixelWindow& window = windows_[j];
    // The 4 x 4 neighbourhood is u0 - 1 .. u0 + 2; a window that does not hold it moves, centred on it.
    if (!window.placed || u0 - 1 < window.u0 || v0 - 1 < window.v0 || u0 + 2 >= window.u0 + kWindow ||
        v0 + 2 >= window.v0 + kWindow) {
      window.u0 = u0 - kWindow / 2 + 1;
      window.v0 = v0 - kWindow / 2 + 1;
      window.placed = true;
      window.values.fill(std::numeric_limits<double>::quiet_NaN());
    }
    double wu[4], dwu[4], wv[4], dwv[4];
    catmull_rom(u - u0, wu, dwu);
    catmull_rom(v - v0, wv, dwv);
    double value = 0, d_u = 0, d_v = 0;
    for (int b = 0; b < 4; ++b)
      for (int a = 0; a < 4; ++a) {
        const double g = pixel_value(j, u0 + a - 1, v0 + b - 1);
        value += wu[a] * wv[b] * g;
        d_u += dwu[a] * wv[b] * g;
        d_v += wu[a] * dwv[b] * g;
      }
    if (gradient) {
      const double iz = 1.0 / x.z();
      // Chain through the pinhole projection u = fx x / z + cx, v = fy y / z + cy.
      gradient->col(j) << d_u * camera_.fx * iz, d_v * camera_.fy * iz,
          -(d_u * camera_.fx * x.x() + d_v * camera_.fy * x.y()) * iz * iz;
    }
    return value;
  };
  // A fixed number of chunks summed in order: the same value for any number of threads.
  const auto n = static_cast<int64_t>(points_.size());
  const int64_t chunks = std::min<int64_t>(kChunks, (n + kMinChunkPoints - 1) / kMinChunkPoints);
  std::array<double, kChunks> partial{};
  parallel_chunks(n, chunks, [&](int64_t chunk, int64_t begin, int64_t end) {
    for (int64_t j = begin; j < end; ++j) partial[chunk] += point_value(size_t(j));
  });
  double sum = 0;
  for (int64_t c = 0; c < chunks; ++c) sum += partial[c];
  if (gradient) *gradient /= double(n);
  return sum / double(n);
}

}  // namespace rag6d
