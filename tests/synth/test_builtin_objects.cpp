#include <catch2/catch.hpp>

#include <map>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "render/mesh_geometry.h"
#include "synth/builtin_objects.h"

using namespace rag6d;

namespace {
// Mean distance from each point of `a` to its nearest neighbour in `b`, in a joint space of
// position (mm) and colour (scaled so that a full colour change counts like 50 mm).
double mean_nearest(const std::vector<Eigen::Matrix<double, 6, 1>>& a,
                    const std::vector<Eigen::Matrix<double, 6, 1>>& b) {
  double total = 0;
  for (const auto& p : a) {
    double best = 1e300;
    for (const auto& q : b) best = std::min(best, (p - q).squaredNorm());
    total += std::sqrt(best);
  }
  return total / a.size();
}
}  // namespace

TEST_CASE("built-in objects are closed, coloured, 50-250 mm and asymmetric") {
  const auto objects = builtin_objects(24);
  REQUIRE(objects.size() >= 5);
  for (const auto& obj : objects) {
    INFO(obj.name);
    const Mesh& m = obj.mesh;
    REQUIRE(m.has_colors());
    CHECK(m.normals.size() == m.vertices.size());
    // Watertight: every edge is shared by exactly two faces, in opposite directions.
    std::map<std::pair<int, int>, int> edges;
    for (const auto& f : m.faces)
      for (int k = 0; k < 3; ++k) ++edges[{f[k], f[(k + 1) % 3]}];
    bool closed = true;
    for (const auto& [e, count] : edges) closed = closed && count == 1 && edges.count({e.second, e.first}) == 1;
    CHECK(closed);

    const double d = diameter(m.vertices);
    CHECK(d >= 50);
    CHECK(d <= 250);

    // No rotation among likely candidates (principal axes, the cube group) maps the coloured
    // surface onto itself: the mean nearest-neighbour distance stays above 3% of the diameter.
    const SurfaceSamples s = sample_surface(m, 400, 7);
    std::vector<Eigen::Matrix<double, 6, 1>> pts;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : s.points) mean += p.cast<double>() / s.points.size();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (size_t i = 0; i < s.points.size(); ++i) {
      Eigen::Matrix<double, 6, 1> v;
      v << s.points[i].cast<double>() - mean, 50.0 * s.colors[i].cast<double>();
      pts.push_back(v);
      cov += (s.points[i].cast<double>() - mean) * (s.points[i].cast<double>() - mean).transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    std::vector<Eigen::Matrix3d> rotations;
    for (int axis = 0; axis < 3; ++axis)
      for (double angle : {M_PI / 2, M_PI, 2 * M_PI / 3})
        rotations.push_back(Eigen::AngleAxisd(angle, eig.eigenvectors().col(axis)).toRotationMatrix());
    for (int axis = 0; axis < 3; ++axis)
      for (double angle : {M_PI / 2, M_PI})
        rotations.push_back(Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix());
    double closest = 1e300;
    for (const auto& R : rotations) {
      auto rotated = pts;
      for (auto& v : rotated) v.head<3>() = R * v.head<3>();
      closest = std::min(closest, mean_nearest(rotated, pts));
    }
    CHECK(closest > 0.03 * d);
  }
}
