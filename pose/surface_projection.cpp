#include "pose/surface_projection.h"

#include <cmath>
#include <limits>

namespace rag6d {

void project_surface_points(const ObjectKeys& object, const Pose& pose, const Intrinsics& camera, PointZBuffer& buffer) {
  buffer.width = camera.width;
  buffer.height = camera.height;
  buffer.point.assign(size_t(camera.width) * camera.height, -1);
  buffer.depth.assign(buffer.point.size(), std::numeric_limits<float>::infinity());
  buffer.covered = 0;
  const Eigen::Matrix3f R = pose.R.cast<float>();
  const Eigen::Vector3f t = pose.t.cast<float>();
  const auto fx = float(camera.fx), fy = float(camera.fy), cx = float(camera.cx), cy = float(camera.cy);
  for (int j = 0; j < object.size(); ++j) {
    const Eigen::Vector3f x = R * object.points.col(j) + t;
    if (x.z() <= 0 || (R * object.normals.col(j)).dot(x) > 0) continue;  // behind or facing away
    const float u = std::floor(fx * x.x() / x.z() + cx + 0.5f);
    const float v = std::floor(fy * x.y() / x.z() + cy + 0.5f);
    if (!(u >= 0 && v >= 0 && u < camera.width && v < camera.height)) continue;
    const size_t pixel = size_t(v) * camera.width + size_t(u);
    if (x.z() >= buffer.depth[pixel]) continue;
    if (buffer.point[pixel] < 0) ++buffer.covered;
    buffer.depth[pixel] = x.z();
    buffer.point[pixel] = j;
  }
}

}  // namespace rag6d
