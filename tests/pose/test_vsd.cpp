#include <catch2/catch.hpp>

#include "pose/vsd.h"

using namespace rag6d;

namespace {

// A 20 x 10 camera; the principal point is off the pixel grid so that no pixel has ratio 1 exactly.
Intrinsics camera() { return {100, 100, 9.5, 4.5, 20, 10}; }

// A fronto-parallel rectangle of depth `z` over columns [x0, x0 + 10) and rows [2, 8): 60 pixels.
cv::Mat rectangle_depth(int x0, float z) {
  cv::Mat d(10, 20, CV_32F, cv::Scalar(0));
  d(cv::Rect(x0, 2, 10, 6)).setTo(z);
  return d;
}

// The scene: the object in the GT pose in front of a wall at 2000 mm.
cv::Mat scene_depth() {
  cv::Mat d(10, 20, CV_32F, cv::Scalar(2000));
  d(cv::Rect(5, 2, 10, 6)).setTo(1000);
  return d;
}

std::vector<double> taus() {
  std::vector<double> t;
  for (int i = 0; i < 10; ++i) t.push_back(0.05 + i * 0.05);
  return t;
}

}  // namespace

TEST_CASE("VSD of the GT pose is 0 for every tau") {
  const cv::Mat gt = rectangle_depth(5, 1000);
  for (double e : vsd(gt, gt, scene_depth(), camera(), 15, taus(), 100)) CHECK(e == 0.0);
}

TEST_CASE("VSD of a pose shifted by 2 columns is the non-overlapping fraction of the union") {
  // GT visible on its 60 pixels; the estimate (columns 7..16) is visible on its 60 pixels too (in
  // front of the wall). Intersection 8 x 6 = 48 pixels at equal distance, union 72: 24 / 72.
  const std::vector<double> e =
      vsd(rectangle_depth(7, 1000), rectangle_depth(5, 1000), scene_depth(), camera(), 15, taus(), 100);
  for (double v : e) CHECK(v == Approx(24.0 / 72.0));
}

TEST_CASE("VSD of a pose 22 mm too far counts every pixel for taus up to 0.2 of the diameter") {
  // The estimate is hidden behind the scene by 22 mm > delta, but visible where the GT is; the
  // distance difference is 22 mm * sqrt(1 + rx^2 + ry^2), i.e. 0.220..0.221 of the 100 mm diameter.
  const std::vector<double> e =
      vsd(rectangle_depth(5, 1022), rectangle_depth(5, 1000), scene_depth(), camera(), 15, taus(), 100);
  const std::vector<double> expected = {1, 1, 1, 1, 0, 0, 0, 0, 0, 0};
  CHECK(e == expected);
}

TEST_CASE("VSD counts pixels without test depth as visible (BOP19)") {
  const cv::Mat missing(10, 20, CV_32F, cv::Scalar(0));
  for (double v : vsd(rectangle_depth(7, 1000), rectangle_depth(5, 1000), missing, camera(), 15, taus(), 100))
    CHECK(v == Approx(24.0 / 72.0));
}

TEST_CASE("VSD is 1 when nothing is visible and when the sphere projections are apart") {
  const cv::Mat empty(10, 20, CV_32F, cv::Scalar(0));
  for (double v : vsd(empty, empty, scene_depth(), camera(), 15, taus(), 100)) CHECK(v == 1.0);

  int renders = 0;
  const DepthRenderer render = [&](const Pose&) {
    ++renders;
    return rectangle_depth(5, 1000);
  };
  Pose gt, far_away;
  gt.t = Eigen::Vector3d(0, 0, 1000);
  far_away.t = Eigen::Vector3d(500, 0, 1000);  // 0.5 apart on the image plane > 2 * 50 / 1000
  for (double v : vsd(far_away, gt, scene_depth(), camera(), 15, taus(), 100, render)) CHECK(v == 1.0);
  CHECK(renders == 0);
  CHECK(sphere_projections_overlap(50, gt.t, Eigen::Vector3d(90, 0, 1000)));
  CHECK_FALSE(sphere_projections_overlap(50, gt.t, Eigen::Vector3d(110, 0, 1000)));
}

TEST_CASE("VSD rejects depth maps of different sizes") {
  CHECK_THROWS_WITH(
      vsd(cv::Mat(5, 5, CV_32F, cv::Scalar(0)), rectangle_depth(5, 1000), scene_depth(), camera(), 15, taus(), 100),
      Catch::Contains("must have the test depth's size"));
}
