#include "pose/refinement.h"

#include "pose/correspondence_objective.h"
#include "pose/so3.h"
#include "pose/surface_projection.h"

namespace rag6d {
namespace {

std::vector<int> visible_points(const ObjectKeys& object, const Pose& pose, const Intrinsics& camera) {
  PointZBuffer buffer;
  project_surface_points(object, pose, camera, buffer);
  std::vector<int> points;
  for (int j : buffer.point)
    if (j >= 0) points.push_back(j);
  return points;
}

// The pose parametrisation around a start pose (see refinement.h).
struct PoseParameters {
  Pose start;
  Eigen::Vector3d centre;                                       // object centre in camera coordinates
  Eigen::Vector3d translation_scale = Eigen::Vector3d::Ones();  // pixels of image motion per mm
  double rotation_scale = 1;                                    // pixels per radian

  Eigen::Matrix3d rotation(const Eigen::VectorXd& theta) const { return so3_exp(theta.head<3>() / rotation_scale); }
  Eigen::Vector3d translation(const Eigen::VectorXd& theta) const {
    return theta.tail<3>().cwiseQuotient(translation_scale);
  }
  Pose pose(const Eigen::VectorXd& theta) const {
    const Eigen::Matrix3d Rw = rotation(theta);
    return {Rw * start.R, Rw * (start.t - centre) + centre + translation(theta)};
  }
};

RefinementResult refine_round(const CorrespondenceObjective& objective, const ObjectKeys& object,
                              const PoseParameters& params, const LbfgsConfig& config) {
  Eigen::Matrix3Xd offsets(3, objective.points().size());  // R0 p + t0 - c
  for (size_t j = 0; j < objective.points().size(); ++j)
    offsets.col(j) = params.start.apply(object.points.col(objective.points()[j]).cast<double>()) - params.centre;
  Eigen::Matrix3Xd camera_points, gradient;
  const SmoothObjective negative_objective = [&](const Eigen::VectorXd& theta, Eigen::VectorXd& g) {
    const Eigen::Matrix3d Rw = params.rotation(theta);
    camera_points = (Rw * offsets).colwise() + (params.centre + params.translation(theta));
    const double value = objective.evaluate(camera_points, &gradient);
    // d/dw (exp(w) y)^T g = J_r(w)^T (y x exp(w)^T g); the sum runs over the points.
    const Eigen::Matrix3Xd rotated_gradient = Rw.transpose() * gradient;
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();
    for (Eigen::Index j = 0; j < offsets.cols(); ++j) torque += offsets.col(j).cross(rotated_gradient.col(j));
    g.resize(6);
    g.head<3>() =
        -so3_right_jacobian(theta.head<3>() / params.rotation_scale).transpose() * torque / params.rotation_scale;
    g.tail<3>() = -gradient.rowwise().sum().cwiseQuotient(params.translation_scale);
    return -value;
  };
  Eigen::VectorXd g;
  const double before = -negative_objective(Eigen::VectorXd::Zero(6), g);
  const LbfgsResult r = minimise_lbfgs(negative_objective, Eigen::VectorXd::Zero(6), config);
  return {params.pose(r.x), before, -r.value, r.iterations, r.stop_reason};
}

}  // namespace

RefinementResult refine_pose(const CorrespondenceDistribution& distribution, const ObjectKeys& object,
                             const Intrinsics& camera, const Pose& start, const RefinementConfig& config) {
  RefinementResult result{start, 0, 0, 0, "no visible points"};
  for (int round = 0; round < config.rounds; ++round) {
    std::vector<int> points = visible_points(object, result.pose, camera);
    if (points.empty()) break;
    PoseParameters params;
    params.start = result.pose;
    params.centre = result.pose.apply(object.centre());
    // Sideways motion moves the image by fx / z per mm, depth only scales it: radius * fx / z^2.
    const double depth = std::max(params.centre.z(), 1e-3), radius = object.diameter / 2;
    const double sideways = camera.fx / depth;
    params.translation_scale = {sideways, sideways, sideways * radius / depth};
    params.rotation_scale = sideways * radius;
    const CorrespondenceObjective objective(distribution, object, camera, std::move(points));
    const RefinementResult r = refine_round(objective, object, params, config.optimiser);
    if (round == 0) result.objective_before = r.objective_before;
    result.pose = r.pose;
    result.objective_after = r.objective_after;
    result.iterations += r.iterations;
    result.stop_reason = r.stop_reason;
  }
  return result;
}

}  // namespace rag6d
