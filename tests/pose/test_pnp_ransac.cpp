#include <catch2/catch.hpp>
#include <random>

#include "pose/pnp_ransac.h"
#include "synthetic_scene.h"

using namespace rag6d;
using namespace rag6d::test;

TEST_CASE("PnP-RANSAC recovers the pose from dense correspondences with 60% outliers", "[pnp]") {
  const Intrinsics camera{500, 500, 160, 120, 320, 240};
  Pose truth;
  truth.R = so3_exp(Eigen::Vector3d(0.1, -0.4, 0.3));
  truth.t = {20, -10, 600};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> box(-50, 50), image(0, 320), unit(0, 1);
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d p(box(rng), box(rng), box(rng));
    points.push_back(p);
    pixels.push_back(unit(rng) < 0.6 ? Eigen::Vector2d(image(rng), image(rng) * 0.75) : camera.project(truth.apply(p)));
  }
  pixels[3] = Eigen::Vector2d(NAN, 0);  // skipped, not fatal
  const PnpRansacResult r = solve_pnp_ransac(pixels, points, camera);
  REQUIRE(r.found);
  CHECK(rotation_error_deg(r.pose, truth) < 0.01);
  CHECK(translation_error_mm(r.pose, truth) < 0.1);
  CHECK(r.inliers.size() > 150);
  CHECK(r.inliers.size() < 260);
  CHECK(std::find(r.inliers.begin(), r.inliers.end(), 3) == r.inliers.end());
}

TEST_CASE("PnP-RANSAC reports bad or insufficient input", "[pnp]") {
  const Intrinsics camera{500, 500, 160, 120, 320, 240};
  CHECK_THROWS_WITH(solve_pnp_ransac({{1, 2}}, {}, camera), Catch::Contains("1 pixels but 0 points"));
  const PnpRansacResult r = solve_pnp_ransac({{1, 2}, {3, 4}}, {{0, 0, 1}, {1, 0, 1}}, camera);
  CHECK_FALSE(r.found);
  CHECK_THAT(r.reason, Catch::Contains("only 2 finite correspondences"));
}
