#include "pose/surface_projection.h"

#include <cmath>
#include <limits>

namespace rag6d {

void project_surface_points(const ObjectKeys& object, const Pose& pose, const Intrinsics& camera,
                            PointZBuffer& buffer) {
  buffer.width = camera.width;
  buffer.height = camera.height;
  buffer.point.assign(size_t(camera.width) * camera.height, -1);
  buffer.depth.assign(buffer.point.size(), std::numeric_limits<float>::infinity());
  buffer.covered = 0;
  const Eigen::Matrix3f R = pose.R.cast<float>();
  const Eigen::Vector3f t = pose.t.cast<float>();
  // Whole-array operations so they vectorise: camera coordinates, and n . (p + R^T t), whose sign is
  // that of the camera-frame normal . view ray (positive = facing away).
  const Eigen::Matrix3Xf x = (R * object.points).colwise() + t;
  const Eigen::Vector3f origin_in_model = R.transpose() * t;
  const Eigen::ArrayXf facing =
      (object.normals.array() * (object.points.colwise() + origin_in_model).array()).colwise().sum().transpose();
  const Eigen::ArrayXf inverse_z = x.row(2).array().inverse().transpose();
  const Eigen::ArrayXf us =
      (float(camera.fx) * x.row(0).transpose().array() * inverse_z + float(camera.cx) + 0.5f).floor();
  const Eigen::ArrayXf vs =
      (float(camera.fy) * x.row(1).transpose().array() * inverse_z + float(camera.cy) + 0.5f).floor();
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    const float z = x(2, j), u = us[j], v = vs[j];
    if (z <= 0 || facing[j] > 0) continue;  // behind or facing away
    if (!(u >= 0 && v >= 0 && u < camera.width && v < camera.height)) continue;
    const size_t pixel = size_t(v) * camera.width + size_t(u);
    if (z >= buffer.depth[pixel]) continue;
    if (buffer.point[pixel] < 0) ++buffer.covered;
    buffer.depth[pixel] = z;
    buffer.point[pixel] = int(j);
  }
}

}  // namespace rag6d
