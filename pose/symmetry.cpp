#include "pose/symmetry.h"

#include <cmath>
#include <stdexcept>

namespace rag6d {

Eigen::Matrix3d axis_angle_rotation(double angle, const Eigen::Vector3d& axis) {
  const double n = axis.norm();
  if (!(n > 0)) throw std::invalid_argument("axis_angle_rotation: the axis has zero length");
  const Eigen::Vector3d a = axis / n;
  const double s = std::sin(angle), c = std::cos(angle);
  Eigen::Matrix3d R = c * Eigen::Matrix3d::Identity();
  R += (a * a.transpose()) * (1.0 - c);
  const Eigen::Vector3d as = a * s;
  Eigen::Matrix3d cross;
  cross << 0.0, -as.z(), as.y(), as.z(), 0.0, -as.x(), -as.y(), as.x(), 0.0;
  return R + cross;
}

std::vector<Pose> symmetry_transformations(const ObjectSymmetries& symmetries, double max_sym_disc_step) {
  if (!(max_sym_disc_step > 0)) throw std::invalid_argument("symmetry_transformations: max_sym_disc_step must be > 0");
  std::vector<Pose> discrete{Pose{}};  // the identity comes first
  discrete.insert(discrete.end(), symmetries.discrete.begin(), symmetries.discrete.end());

  std::vector<Pose> continuous;
  for (const ContinuousSymmetry& sym : symmetries.continuous) {
    const int steps = static_cast<int>(std::ceil(M_PI / max_sym_disc_step));
    const double step = 2.0 * M_PI / steps;
    for (int i = 0; i < steps; ++i) {
      Pose p;
      p.R = axis_angle_rotation(i * step, sym.axis);
      p.t = -(p.R * sym.offset) + sym.offset;  // rotation about the axis through `offset`
      continuous.push_back(p);
    }
  }
  if (continuous.empty()) return discrete;

  std::vector<Pose> combined;
  combined.reserve(discrete.size() * continuous.size());
  for (const Pose& d : discrete)
    for (const Pose& c : continuous) combined.push_back({c.R * d.R, c.R * d.t + c.t});
  return combined;
}

}  // namespace rag6d
