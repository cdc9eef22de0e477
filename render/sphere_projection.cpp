#include "render/sphere_projection.h"

#include <cmath>

namespace rag6d {

namespace {

// One axis: a circle at lateral offset a and depth z; focal length f and principal point c.
bool tangent_interval(double f, double c, double a, double z, double r, double& lo, double& hi) {
  const double d = std::hypot(a, z);
  if (d <= r) return false;
  const double angle = std::atan2(a, z), half = std::asin(r / d);
  if (angle + half >= M_PI / 2 || angle - half <= -M_PI / 2) return false;
  lo = c + f * std::tan(angle - half);
  hi = c + f * std::tan(angle + half);
  return true;
}

}  // namespace

bool projected_sphere_extent(const Intrinsics& camera, const Eigen::Vector3d& centre, double radius,
                             Eigen::Vector2d& min, Eigen::Vector2d& max) {
  return tangent_interval(camera.fx, camera.cx, centre.x(), centre.z(), radius, min.x(), max.x()) &&
         tangent_interval(camera.fy, camera.cy, centre.y(), centre.z(), radius, min.y(), max.y());
}

}  // namespace rag6d
