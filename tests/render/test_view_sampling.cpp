#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include "render/view_sampling.h"

using namespace rag6d;

TEST_CASE("icosphere levels give 12, 42 and 162 nearly uniform unit directions", "[views]") {
  const int expected[] = {12, 42, 162};
  for (int level = 0; level <= 2; ++level) {
    const std::vector<Eigen::Vector3d> d = icosphere_directions(level);
    REQUIRE(d.size() == static_cast<size_t>(expected[level]));
    double closest_min = 10, closest_max = 0;
    for (size_t i = 0; i < d.size(); ++i) {
      CHECK(d[i].norm() == Approx(1));
      double closest = 10;
      for (size_t j = 0; j < d.size(); ++j)
        if (j != i) closest = std::min(closest, (d[i] - d[j]).norm());
      closest_min = std::min(closest_min, closest);
      closest_max = std::max(closest_max, closest);
    }
    CHECK(closest_min > 0.75 * closest_max);  // no duplicates, no clusters
  }
}

TEST_CASE("look-at poses put the centre on the optical axis with the model's z up", "[views]") {
  const Eigen::Vector3d center(5, -3, 12);
  for (const Eigen::Vector3d& d : icosphere_directions(1)) {
    const Pose pose = look_at_pose(center, d, 400);
    REQUIRE((pose.R * pose.R.transpose()).isIdentity(1e-12));
    REQUIRE(pose.R.determinant() == Approx(1));
    REQUIRE(pose.apply(center).isApprox(Eigen::Vector3d(0, 0, 400), 1e-9));
    REQUIRE(pose.apply(center + 400 * d).norm() < 1e-9);  // the camera sits at centre + distance * direction
    // The model's +z axis points up in the image (negative camera y) unless we look along it.
    const Eigen::Vector3d z_in_camera = pose.R * Eigen::Vector3d::UnitZ();
    if (std::abs(d.z()) < 0.99) REQUIRE(z_in_camera.y() < 0);
    REQUIRE(std::abs(z_in_camera.x()) < 1e-12);
  }
  for (double sign : {1.0, -1.0}) {  // straight above and below: still a valid rotation, model +y up
    const Pose pole = look_at_pose(center, {0, 0, sign}, 300);
    CHECK(pole.R.allFinite());
    CHECK(pole.R.determinant() == Approx(1));
    CHECK((pole.R * Eigen::Vector3d::UnitY()).y() == Approx(-1));
  }
}

TEST_CASE("in-plane rotations spin about the optical axis, the fit distance frames the sphere", "[views]") {
  const std::vector<Pose> poses = sample_view_poses(Eigen::Vector3d::Zero(), 500, 0, 4);
  REQUIRE(poses.size() == 48);
  const Eigen::Matrix3d quarter_turn = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  CHECK((poses[5].R * poses[4].R.transpose()).isApprox(quarter_turn, 1e-12));
  CHECK(poses[1].R.row(2).isApprox(poses[0].R.row(2)));  // same viewing direction
  CHECK(poses[1].t.isApprox(poses[0].t));

  const Intrinsics k{600, 600, 319.5, 239.5, 640, 480};
  const double diameter = 200, distance = distance_to_fit(diameter, k, 0.5);
  // A sphere of that diameter seen from there subtends half of the 480 px side.
  const double half_angle = std::asin(diameter / 2 / distance);
  CHECK(2 * k.fy * std::tan(half_angle) == Approx(240));
}
