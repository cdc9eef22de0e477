#include <catch2/catch.hpp>

#include <Eigen/LU>
#include <cmath>

#include "pose/symmetry.h"

using namespace rag6d;

TEST_CASE("symmetry transformations: no symmetry gives the identity alone") {
  const auto syms = symmetry_transformations({}, 0.01);
  REQUIRE(syms.size() == 1);
  CHECK(syms[0].R.isIdentity(0));
  CHECK(syms[0].t.isZero(0));
}

TEST_CASE("symmetry transformations: identity first, then the discrete ones as given") {
  ObjectSymmetries s;
  Pose flip;
  flip.R = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  flip.t = Eigen::Vector3d(1, 2, 0);
  s.discrete = {flip};
  const auto syms = symmetry_transformations(s, 0.01);
  REQUIRE(syms.size() == 2);
  CHECK(syms[0].R.isIdentity(0));
  CHECK(syms[1].R == flip.R);
  CHECK(syms[1].t == flip.t);
}

TEST_CASE("symmetry transformations: a continuous symmetry is sampled at ceil(pi / step) angles from 0") {
  ObjectSymmetries s;
  s.continuous = {{Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(10, 0, 0)}};
  // ceil(pi / 0.01) = ceil(314.159...) = 315 samples, 2 pi / 315 apart, the first being the identity.
  const auto syms = symmetry_transformations(s, 0.01);
  REQUIRE(syms.size() == 315);
  CHECK(syms[0].R.isIdentity(1e-15));
  CHECK(syms[0].t.isZero(1e-12));
  const double step = 2 * M_PI / 315;
  CHECK(std::acos((syms[1].R.trace() - 1) / 2) == Approx(step).epsilon(1e-12));
  // A rotation about the axis through the offset keeps every point of that axis fixed.
  for (const Pose& p : syms) CHECK((p.apply(Eigen::Vector3d(10, 0, 5)) - Eigen::Vector3d(10, 0, 5)).norm() < 1e-9);
  CHECK(symmetry_transformations(s, 0.1).size() == 32);  // ceil(31.4159...)
}

TEST_CASE("symmetry transformations: discrete x continuous compose as cont * disc") {
  ObjectSymmetries s;
  Pose flip;
  flip.R = Eigen::Vector3d(1, -1, -1).asDiagonal();  // 180 degrees about x
  s.discrete = {flip};
  s.continuous = {{Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero()}};
  const auto syms = symmetry_transformations(s, 0.01);
  REQUIRE(syms.size() == 2 * 315);
  const Eigen::Matrix3d c1 = axis_angle_rotation(2 * M_PI / 315, Eigen::Vector3d::UnitZ());
  CHECK((syms[315 + 1].R - c1 * flip.R).norm() < 1e-15);
}

TEST_CASE("axis_angle_rotation is a proper rotation about the normalised axis") {
  const Eigen::Matrix3d R = axis_angle_rotation(M_PI / 2, Eigen::Vector3d(0, 0, 5));
  CHECK((R * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm() < 1e-15);
  CHECK(R.determinant() == Approx(1.0));
  CHECK_THROWS(axis_angle_rotation(1.0, Eigen::Vector3d::Zero()));
}
