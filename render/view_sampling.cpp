#include "render/view_sampling.h"

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <stdexcept>

namespace rag6d {

std::vector<Eigen::Vector3d> icosphere_directions(int level) {
  if (level < 0 || level > 6) throw std::invalid_argument("icosphere_directions: level must be in 0..6");
  const double phi = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> v = {{-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0},
                                    {0, -1, phi}, {0, 1, phi}, {0, -1, -phi}, {0, 1, -phi},
                                    {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1}};
  for (Eigen::Vector3d& p : v) p.normalize();
  std::vector<Eigen::Vector3i> faces = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                        {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                        {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                        {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> midpoint;  // each edge is split once, shared by its two faces
    auto split = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return midpoint[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> finer;
    for (const Eigen::Vector3i& f : faces) {
      const int ab = split(f[0], f[1]), bc = split(f[1], f[2]), ca = split(f[2], f[0]);
      finer.insert(finer.end(), {{f[0], ab, ca}, {f[1], bc, ab}, {f[2], ca, bc}, {ab, bc, ca}});
    }
    faces = finer;
  }
  return v;
}

Pose look_at_pose(const Eigen::Vector3d& center, const Eigen::Vector3d& direction, double distance) {
  if (!(distance > 0) || direction.norm() == 0)
    throw std::invalid_argument("look_at_pose: need a direction and distance > 0");
  const Eigen::Vector3d forward = -direction.normalized();  // camera +z, towards the centre
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (up.cross(forward).norm() < 1e-6) up = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d down = -(up - up.dot(forward) * forward).normalized();  // camera +y
  const Eigen::Vector3d right = down.cross(forward);                            // camera +x
  Pose pose;
  pose.R.row(0) = right.transpose();
  pose.R.row(1) = down.transpose();
  pose.R.row(2) = forward.transpose();
  pose.t = -pose.R * (center + distance * direction.normalized());
  return pose;
}

double distance_to_fit(double diameter, const Intrinsics& camera, double fill) {
  if (!(fill > 0 && fill <= 1)) throw std::invalid_argument("distance_to_fit: fill must be in (0, 1]");
  const double side = std::min(camera.width, camera.height);
  const double focal = std::min(camera.fx, camera.fy);
  // The sphere's silhouette half-angle asin(r / d) must equal the half-angle of fill * side.
  const double half_angle = std::atan(fill * side / 2 / focal);
  return diameter / 2 / std::sin(half_angle);
}

std::vector<Pose> sample_view_poses(const Eigen::Vector3d& center, double distance, int level, int inplane_steps) {
  if (inplane_steps < 1) throw std::invalid_argument("sample_view_poses: inplane_steps must be >= 1");
  std::vector<Pose> poses;
  for (const Eigen::Vector3d& d : icosphere_directions(level)) {
    const Pose view = look_at_pose(center, d, distance);
    for (int k = 0; k < inplane_steps; ++k) {
      const Eigen::Matrix3d spin =
          Eigen::AngleAxisd(2 * M_PI * k / inplane_steps, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      poses.push_back(Pose{spin, Eigen::Vector3d::Zero()} * view);
    }
  }
  return poses;
}

}  // namespace rag6d
