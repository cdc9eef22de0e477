#include <catch2/catch.hpp>

#include <cmath>

#include "pose/pose_error.h"
#include "pose/symmetry.h"

using namespace rag6d;

namespace {

// The 8 corners of a 2a x 2b x 2c box centred at the origin.
Eigen::Matrix3Xd box_corners(double a, double b, double c) {
  Eigen::Matrix3Xd p(3, 8);
  int i = 0;
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1}) p.col(i++) = Eigen::Vector3d(sx * a, sy * b, sz * c);
  return p;
}

Pose at(double x, double y, double z) {
  Pose p;
  p.t = Eigen::Vector3d(x, y, z);
  return p;
}

const std::vector<Pose> kIdentityOnly = {Pose{}};

}  // namespace

TEST_CASE("MSSD is 0 for the GT pose and the translation length for a shifted one") {
  const Eigen::Matrix3Xd pts = box_corners(10, 20, 30);
  CHECK(mssd(at(0, 0, 500), at(0, 0, 500), pts, kIdentityOnly) == 0.0);
  CHECK(mssd(at(3, 4, 500), at(0, 0, 500), pts, kIdentityOnly) == Approx(5.0));
}

TEST_CASE("MSSD takes the largest point distance: a rotation moves the far corner most") {
  const Eigen::Matrix3Xd pts = box_corners(10, 20, 30);
  Pose est = at(0, 0, 500);
  est.R = axis_angle_rotation(M_PI, Eigen::Vector3d::UnitZ());  // (x, y) -> (-x, -y)
  // Every corner moves by 2 * |(x, y)| = 2 * sqrt(10^2 + 20^2).
  CHECK(mssd(est, at(0, 0, 500), pts, kIdentityOnly) == Approx(2 * std::sqrt(500.0)));
  // With that rotation declared a symmetry of the box, the error vanishes.
  ObjectSymmetries s;
  s.discrete = {Pose{axis_angle_rotation(M_PI, Eigen::Vector3d::UnitZ()), Eigen::Vector3d::Zero()}};
  CHECK(mssd(est, at(0, 0, 500), pts, symmetry_transformations(s)) < 1e-12);
}

TEST_CASE("MSSD with symmetries about an axis off the origin") {
  const Eigen::Vector3d o(5, 0, 0);
  const Eigen::Matrix3Xd pts = box_corners(10, 20, 30).colwise() + o;
  // The estimate is the GT rotated by pi about the z axis through o: R = Rz(pi), t = -R o + o.
  const Eigen::Matrix3d Rz = axis_angle_rotation(M_PI, Eigen::Vector3d::UnitZ());
  Pose est = at(0, 0, 500);
  est.R = Rz;
  est.t += -Rz * o + o;
  CHECK(mssd(est, at(0, 0, 500), pts, kIdentityOnly) > 40);

  ObjectSymmetries discrete;
  discrete.discrete = {Pose{Rz, -Rz * o + o}};
  CHECK(mssd(est, at(0, 0, 500), pts, symmetry_transformations(discrete)) < 1e-9);

  // Sampled every 2 pi / 315, the continuous symmetry misses pi by half a step: the corners,
  // sqrt(10^2 + 20^2) from the axis, end up 2 r sin(pi / 630) from their symmetric position.
  ObjectSymmetries continuous;
  continuous.continuous = {{Eigen::Vector3d::UnitZ(), o}};
  CHECK(mssd(est, at(0, 0, 500), pts, symmetry_transformations(continuous)) ==
        Approx(2 * std::sqrt(500.0) * std::sin(M_PI / 630)));
}

TEST_CASE("MSPD is the largest projected displacement in pixels") {
  const Eigen::Matrix3Xd pts = box_corners(10, 20, 30);
  Eigen::Matrix3d K;
  K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
  // A shift of 1 mm in x at depth z moves a point by 600 / z px; the nearest corners (z = 470) most.
  CHECK(mspd(at(1, 0, 500), at(0, 0, 500), K, pts, kIdentityOnly) == Approx(600.0 / 470.0));
  CHECK(mspd(at(0, 0, 500), at(0, 0, 500), K, pts, kIdentityOnly) == 0.0);
}

TEST_CASE("ADD is the mean distance, ADD-S the mean nearest-neighbour distance") {
  const Eigen::Matrix3Xd pts = box_corners(10, 20, 30);
  CHECK(add(at(3, 4, 500), at(0, 0, 500), pts) == Approx(5.0));
  Pose est = at(0, 0, 500);
  est.R = axis_angle_rotation(M_PI, Eigen::Vector3d::UnitZ());
  CHECK(add(est, at(0, 0, 500), pts) == Approx(2 * std::sqrt(500.0)));
  // The rotated box has the same corners: every GT corner has an estimated corner on it.
  CHECK(adds(est, at(0, 0, 500), pts) < 1e-12);
  // A 1 mm shift along x: each corner's nearest shifted corner is 1 mm away.
  CHECK(adds(at(1, 0, 500), at(0, 0, 500), pts) == Approx(1.0));
  CHECK_THROWS(add(est, est, Eigen::Matrix3Xd(3, 0)));
}

TEST_CASE("ADD-S equals a brute-force nearest-neighbour mean on random points") {
  Eigen::Matrix3Xd pts = Eigen::Matrix3Xd::Random(3, 400) * 50;
  Pose est = at(2, -1, 510);
  est.R = axis_angle_rotation(0.3, Eigen::Vector3d(1, 2, 3));
  const Pose gt = at(0, 0, 500);
  const Eigen::Matrix3Xd pe = transform_points(est, pts), pg = transform_points(gt, pts);
  double sum = 0;
  for (int i = 0; i < pg.cols(); ++i) sum += (pe.colwise() - pg.col(i)).colwise().norm().minCoeff();
  CHECK(adds(est, gt, pts) == Approx(sum / pg.cols()).epsilon(1e-12));
}
