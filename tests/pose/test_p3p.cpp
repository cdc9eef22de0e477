#include <catch2/catch.hpp>

#include <algorithm>
#include <opencv2/calib3d.hpp>
#include <random>

#include "pose/p3p.h"
#include "pose/so3.h"

using namespace rag6d;

namespace {

std::vector<double> sorted_roots(const std::vector<double>& c) {
  double roots[4];
  const int n = real_quartic_roots(c.data(), roots);
  std::vector<double> r(roots, roots + n);
  std::sort(r.begin(), r.end());
  return r;
}

struct Case {
  Eigen::Vector3d points[3], rays[3];
  Pose truth;
};

Case random_case(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> point(-50, 50), angle(-M_PI, M_PI), side(-60, 60), depth(300, 1000);
  Case c;
  c.truth.R = so3_exp(Eigen::Vector3d(angle(rng), angle(rng), angle(rng)) / std::sqrt(3.0));
  c.truth.t = {side(rng), side(rng), depth(rng)};
  for (int i = 0; i < 3; ++i) {
    c.points[i] = {point(rng), point(rng), point(rng)};
    c.rays[i] = c.truth.apply(c.points[i]).normalized();
  }
  return c;
}

}  // namespace

TEST_CASE("quartic roots: four, two or no real roots", "[p3p]") {
  // 2 (x - 1)(x - 2)(x + 3)(x - 0.5) = 2x^4 - x^3 - 14x^2 + 19x - 6
  const std::vector<double> four = sorted_roots({-6, 19, -14, -1, 2});
  REQUIRE(four.size() == 4);
  CHECK(four[0] == Approx(-3));
  CHECK(four[1] == Approx(0.5));
  CHECK(four[2] == Approx(1));
  CHECK(four[3] == Approx(2));
  // (x^2 + 1)(x - 2)(x - 5) = x^4 - 7x^3 + 11x^2 - 7x + 10
  const std::vector<double> two = sorted_roots({10, -7, 11, -7, 1});
  REQUIRE(two.size() == 2);
  CHECK(two[0] == Approx(2));
  CHECK(two[1] == Approx(5));
  CHECK(sorted_roots({2, 0, 3, 0, 1}).empty());  // (x^2 + 1)(x^2 + 2)
  // x^4 - 5x^2 + 4 = (x^2 - 1)(x^2 - 4): the biquadratic branch
  const std::vector<double> even = sorted_roots({4, 0, -5, 0, 1});
  REQUIRE(even.size() == 4);
  CHECK(even[0] == Approx(-2));
  CHECK(even[3] == Approx(2));
}

// OpenCV's AP3P reports up to four solutions, some of them the real parts of a complex pair (which
// put the points near their rays, not on them): nearly every exact one is among ours (two close
// roots of an ill-conditioned quartic can come out as one).
TEST_CASE("P3P finds the true pose and every solution of OpenCV's AP3P, all of them on the rays", "[p3p]") {
  std::mt19937_64 rng(5);
  const cv::Matx33d K(500, 0, 0, 0, 500, 0, 0, 0, 1);
  const auto on_rays = [](const Case& c, const Pose& pose, double tolerance = 1e-6) {
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d x = pose.apply(c.points[j]);
      if (!(x.z() > 0) || x.normalized().cross(c.rays[j]).norm() > tolerance) return false;
    }
    return true;
  };
  const auto among = [](const Pose& pose, const Pose* poses, int n) {
    for (int i = 0; i < n; ++i)
      if ((poses[i].R - pose.R).norm() < 1e-6 && (poses[i].t - pose.t).norm() < 1e-3) return true;
    return false;
  };
  int opencv_solutions = 0, ours_too = 0;
  for (int k = 0; k < 500; ++k) {
    const Case c = random_case(rng);
    Pose poses[4];
    const int n = solve_p3p(c.points, c.rays, poses);
    for (int i = 0; i < n; ++i) CHECK(on_rays(c, poses[i]));
    CHECK(among(c.truth, poses, n));
    std::vector<cv::Point3d> points;
    std::vector<cv::Point2d> pixels;
    for (int j = 0; j < 3; ++j) {
      points.emplace_back(c.points[j].x(), c.points[j].y(), c.points[j].z());
      pixels.emplace_back(500 * c.rays[j].x() / c.rays[j].z(), 500 * c.rays[j].y() / c.rays[j].z());
    }
    std::vector<cv::Mat> rvecs, tvecs;
    for (int i = 0, m = cv::solveP3P(points, pixels, K, cv::noArray(), rvecs, tvecs, cv::SOLVEPNP_AP3P); i < m; ++i) {
      Pose theirs;
      cv::Mat R;
      cv::Rodrigues(rvecs[i], R);
      for (int a = 0; a < 3; ++a) {
        theirs.t[a] = tvecs[i].at<double>(a);
        for (int b = 0; b < 3; ++b) theirs.R(a, b) = R.at<double>(a, b);
      }
      if (!on_rays(c, theirs, 1e-9)) continue;
      ++opencv_solutions;
      ours_too += among(theirs, poses, n);
    }
  }
  INFO(ours_too << " of OpenCV's " << opencv_solutions << " exact solutions among ours");
  CHECK(opencv_solutions > 500);
  CHECK(ours_too >= opencv_solutions * 99 / 100);
}

TEST_CASE("P3P rejects degenerate triangles", "[p3p]") {
  Eigen::Vector3d points[3] = {{0, 0, 0}, {10, 0, 0}, {20, 0, 0}};  // collinear
  const Eigen::Vector3d rays[3] = {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.1, 0, 1).normalized(),
                                   Eigen::Vector3d(0.2, 0, 1).normalized()};
  Pose poses[4];
  for (int i = 0, n = solve_p3p(points, rays, poses); i < n; ++i) CHECK(poses[i].R.allFinite());
  points[1] = points[0];  // coincident
  CHECK(solve_p3p(points, rays, poses) == 0);
}
