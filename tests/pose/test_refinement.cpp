#include <catch2/catch.hpp>

#include "pose/correspondence_objective.h"
#include "pose/lbfgs.h"
#include "pose/refinement.h"
#include "pose/surface_projection.h"
#include "synthetic_scene.h"

using namespace rag6d;
using namespace rag6d::test;

TEST_CASE("refine_pose reduces the error of a perturbed pose", "[refinement]") {
  const SyntheticScene scene = make_scene(0.5);
  const CorrespondenceDistribution distribution(scene.query, scene.object.keys);
  for (const auto& [angle, shift] : {std::pair{0.0, 0.0}, {3.0, 3.0}, {6.0, 8.0}}) {
    DYNAMIC_SECTION("perturbed by " << angle << " deg and " << shift << " mm") {
      const Pose start = perturb(scene.truth, angle, shift);
      const RefinementResult r = refine_pose(distribution, scene.object, scene.camera, start);
      const double rotation = rotation_error_deg(r.pose, scene.truth),
                   translation = translation_error_mm(r.pose, scene.truth);
      INFO("after " << r.iterations << " iterations (" << r.stop_reason << "): " << rotation << " deg, " << translation
                    << " mm, dt " << (r.pose.t - scene.truth.t).transpose() << ", objective " << r.objective_before
                    << " -> " << r.objective_after);
      CHECK(rotation < 0.5);
      CHECK(translation < 1.0);
    }
  }
}

TEST_CASE("the correspondence objective's gradient matches central differences", "[refinement]") {
  const SyntheticScene scene = make_scene(0.5);
  const CorrespondenceDistribution distribution(scene.query, scene.object.keys);
  PointZBuffer buffer;
  const Pose pose = perturb(scene.truth, 2.0, 2.0);
  project_surface_points(scene.object, pose, scene.camera, buffer);
  std::vector<int> points;
  for (int j : buffer.point)
    if (j >= 0 && points.size() < 40) points.push_back(j);
  const CorrespondenceObjective objective(distribution, scene.object, scene.camera, points);
  Eigen::Matrix3Xd x(3, points.size()), gradient;
  for (size_t j = 0; j < points.size(); ++j) x.col(j) = pose.apply(scene.object.points.col(points[j]).cast<double>());
  objective.evaluate(x, &gradient);
  REQUIRE(gradient.norm() > 0);
  const double h = 1e-4;  // mm: far below a pixel (about 2 mm here), the interpolant is C1
  for (Eigen::Index j = 0; j < x.cols(); ++j)
    for (int a = 0; a < 3; ++a) {
      Eigen::Matrix3Xd plus = x, minus = x;
      plus(a, j) += h;
      minus(a, j) -= h;
      const double numeric = (objective.evaluate(plus, nullptr) - objective.evaluate(minus, nullptr)) / (2 * h);
      INFO("point " << j << " axis " << a);
      CHECK(gradient(a, j) == Approx(numeric).margin(1e-6).epsilon(1e-3));
    }
}

TEST_CASE("the correspondence objective's cached pixel values give the values of a fresh objective", "[refinement]") {
  const SyntheticScene scene = make_scene(0.5);
  const CorrespondenceDistribution distribution(scene.query, scene.object.keys);
  PointZBuffer buffer;
  project_surface_points(scene.object, scene.truth, scene.camera, buffer);
  std::vector<int> points;
  for (int j : buffer.point)
    if (j >= 0 && points.size() < 300) points.push_back(j);
  const auto camera_points = [&](const Pose& pose) {
    Eigen::Matrix3Xd x(3, points.size());
    for (size_t j = 0; j < points.size(); ++j) x.col(j) = pose.apply(scene.object.points.col(points[j]).cast<double>());
    return x;
  };
  // One objective follows a path that moves its windows (shifts of up to 8 mm, several pixels) and
  // comes back; at every step it must agree exactly with an objective that has cached nothing.
  const CorrespondenceObjective used(distribution, scene.object, scene.camera, points);
  for (const auto& [angle, shift] : {std::pair{0.0, 0.0}, {2.0, 3.0}, {6.0, 8.0}, {0.0, 0.0}, {1.0, 1.0}}) {
    const Eigen::Matrix3Xd x = camera_points(perturb(scene.truth, angle, shift));
    const CorrespondenceObjective fresh(distribution, scene.object, scene.camera, points);
    Eigen::Matrix3Xd used_gradient, fresh_gradient;
    INFO(angle << " deg, " << shift << " mm");
    CHECK(used.evaluate(x, &used_gradient) == fresh.evaluate(x, &fresh_gradient));
    CHECK(used_gradient == fresh_gradient);
  }
}

TEST_CASE("the correspondence objective floors points outside the image at -ln M", "[refinement]") {
  const SyntheticScene scene = make_scene(0.0);
  const CorrespondenceDistribution distribution(scene.query, scene.object.keys);
  const CorrespondenceObjective objective(distribution, scene.object, scene.camera, {0, 1, 2});
  Eigen::Matrix3Xd far_left(3, 3), gradient;
  far_left.colwise() = Eigen::Vector3d(-1000, 0, 400);
  CHECK(objective.evaluate(far_left, &gradient) == Approx(-std::log(double(scene.object.size()))));
  CHECK(gradient.isZero());
  far_left.row(2).setConstant(-5);  // behind the camera
  CHECK(objective.evaluate(far_left, nullptr) == Approx(-std::log(double(scene.object.size()))));
}

TEST_CASE("L-BFGS minimises the Rosenbrock function", "[refinement]") {
  const SmoothObjective rosenbrock = [](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    g.resize(2);
    g << -2 * (1 - x[0]) - 400 * x[0] * (x[1] - x[0] * x[0]), 200 * (x[1] - x[0] * x[0]);
    return (1 - x[0]) * (1 - x[0]) + 100 * (x[1] - x[0] * x[0]) * (x[1] - x[0] * x[0]);
  };
  LbfgsConfig config;
  config.max_iterations = 200;
  const LbfgsResult r = minimise_lbfgs(rosenbrock, Eigen::Vector2d(-1.2, 1.0), config);
  INFO("stopped by " << r.stop_reason << " after " << r.iterations << " iterations");
  CHECK(r.x[0] == Approx(1.0).margin(1e-4));
  CHECK(r.x[1] == Approx(1.0).margin(1e-4));
  CHECK(r.iterations < 100);
}

TEST_CASE("the SO(3) right Jacobian matches finite differences of the exponential map", "[refinement]") {
  for (const Eigen::Vector3d& w : {Eigen::Vector3d(0.3, -0.2, 0.9), Eigen::Vector3d(1e-8, 0, 2e-8)}) {
    const Eigen::Matrix3d J = so3_right_jacobian(w);
    for (int a = 0; a < 3; ++a) {
      const double h = 1e-6;
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(a) * h;
      // exp(w)^T exp(w + e) = exp([J e]x) to first order, so its log / h is column a of J.
      const Eigen::Vector3d column = so3_log(so3_exp(w).transpose() * so3_exp(w + e)) / h;
      CHECK((column - J.col(a)).norm() < 1e-5);
    }
  }
}
